//! One module per subcommand of the binary.

pub mod model;
pub mod solve;
pub mod study;
pub mod sweep;
pub mod verify;
