//! The raw bindings that bindgen generates from `ffi/ipopt_shim.h`: Ipopt's C interface and
//! gaitopt's option-registry shim. Nothing outside `crate::ipopt` sees them, and every call into
//! them goes through the safe layer of this module's siblings.

#![allow(non_upper_case_globals, non_camel_case_types, non_snake_case, dead_code)]
#![allow(clippy::all)]

include!(concat!(env!("OUT_DIR"), "/ipopt_bindings.rs"));
