//! Build script: finds Debian's Ipopt 3.11 through pkg-config, compiles the small C++ shim under
//! `ffi/` with `cc`, and runs bindgen over `ffi/ipopt_shim.h` (Ipopt's C interface plus the shim)
//! into `$OUT_DIR/ipopt_bindings.rs`, which only `src/ipopt/sys.rs` includes. With the feature
//! `mumps-bench` only, bindgen also runs over MUMPS's C interface into
//! `$OUT_DIR/mumps_bindings.rs` for `benches/kkt.rs` (MUMPS ships no pkg-config file: its
//! sequential headers are looked for in `GAITOPT_MUMPS_INCLUDE`, else Debian's folder).
//!
//! Only `-lipopt` is linked: Debian's shared libipopt brings MUMPS, LAPACK, BLAS and gfortran
//! with it, whereas the full `pkg-config --libs ipopt` line needs BLAS/LAPACK development links
//! that a machine with only the runtime packages lacks.

use std::env;
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=ffi/ipopt_shim.h");
    println!("cargo:rerun-if-changed=ffi/ipopt_shim.cpp");

    let ipopt =
        pkg_config::Config::new().range_version("3.11".."3.12").cargo_metadata(false).probe("ipopt").unwrap_or_else(
            |e| {
                panic!(
                    "gaitopt needs Ipopt 3.11 found through pkg-config (Debian: coinor-libipopt-dev, \
                 installed by scripts/setup): {e}"
                )
            },
        );

    let mut shim = cc::Build::new();
    shim.cpp(true)
        .file("ffi/ipopt_shim.cpp")
        .include("ffi")
        .warnings(true)
        // Ipopt's headers need this definition, which pkg-config's Cflags carry.
        .define("HAVE_CSTDDEF", None);
    for dir in &ipopt.include_paths {
        // As system headers: Ipopt's own headers are not warning-clean.
        shim.flag("-isystem").flag(dir.to_string_lossy().as_ref());
    }
    shim.compile("gaitopt_ipopt_shim");

    for dir in &ipopt.link_paths {
        println!("cargo:rustc-link-search=native={}", dir.display());
    }
    println!("cargo:rustc-link-lib=dylib=ipopt");

    let mut bindings = bindgen::Builder::default()
        .header("ffi/ipopt_shim.h")
        .clang_arg("-DHAVE_CSTDDEF")
        .allowlist_function("CreateIpoptProblem|FreeIpoptProblem|IpoptSolve")
        .allowlist_function("AddIpopt(Str|Num|Int)Option|SetIntermediateCallback|SetIpoptProblemScaling")
        .allowlist_function("gaitopt_.*")
        .allowlist_function("LSL_setMA27")
        .allowlist_type("ApplicationReturnStatus|gaitopt_option_kind")
        .layout_tests(false)
        .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()));
    for dir in &ipopt.include_paths {
        bindings = bindings.clang_arg(format!("-I{}", dir.display()));
    }
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    bindings
        .generate()
        .expect("bindgen could not read ffi/ipopt_shim.h (is libclang-dev installed?)")
        .write_to_file(out.join("ipopt_bindings.rs"))
        .expect("could not write the Ipopt bindings into OUT_DIR");

    if env::var_os("CARGO_FEATURE_MUMPS_BENCH").is_some() {
        mumps_bindings(&out);
    }
}

/// Where Debian's libmumps-seq-dev puts the sequential build's headers (its dummy `mpi.h`).
const DEBIAN_MUMPS_INCLUDE: &str = "/usr/include/mumps_seq";

/// The variable that names the folder of MUMPS's sequential headers, when not Debian's.
const MUMPS_INCLUDE_VARIABLE: &str = "GAITOPT_MUMPS_INCLUDE";

/// benches/kkt.rs times MUMPS itself (sequential build, its dummy MPI headers).
fn mumps_bindings(out: &std::path::Path) {
    println!("cargo:rerun-if-changed=ffi/mumps_bench.h");
    println!("cargo:rerun-if-env-changed={MUMPS_INCLUDE_VARIABLE}");
    let include =
        env::var_os(MUMPS_INCLUDE_VARIABLE).map_or_else(|| PathBuf::from(DEBIAN_MUMPS_INCLUDE), PathBuf::from);
    if !include.join("mpi.h").is_file() {
        panic!(
            "the feature `mumps-bench` needs MUMPS's sequential headers (their dummy mpi.h), not found in {}: \
             install libmumps-seq-dev (coinor-libipopt-dev brings it, scripts/setup) or set {MUMPS_INCLUDE_VARIABLE} to their folder",
            include.display()
        );
    }
    println!("cargo:rustc-link-arg-benches=-ldmumps_seq");
    bindgen::Builder::default()
        .header("ffi/mumps_bench.h")
        .clang_arg(format!("-I{}", include.display()))
        .allowlist_function("dmumps_c")
        .allowlist_type("DMUMPS_STRUC_C")
        .layout_tests(false)
        .generate()
        .expect("bindgen could not read ffi/mumps_bench.h (MUMPS's headers come with libmumps-seq-dev)")
        .write_to_file(out.join("mumps_bindings.rs"))
        .expect("could not write the MUMPS bindings into OUT_DIR");
}
