//! One module per subcommand of the binary.

pub mod animate;
pub mod model;
pub mod report;
pub mod solve;
pub mod sweep;
pub mod verify;
