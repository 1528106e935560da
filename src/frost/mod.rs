//! The authors' FROST gait libraries in our tools: a MAT 5 reader ([`mat5`]), the libraries'
//! per-speed phases unpacked from FROST's variable vector ([`library`]), and their import as our
//! solution files ([`import`]).

pub mod import;
pub mod library;
pub mod mat5;
pub mod table;
