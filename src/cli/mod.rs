//! One module per subcommand of the binary.

#[cfg(feature = "report")]
pub mod animate;
pub mod import_frost;
pub mod model;
#[cfg(feature = "report")]
pub mod report;
pub mod solve;
pub mod study;
pub mod sweep;
pub mod verify;

/// How a command ended when it ran: the process's exit status follows from it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// It reached its goal (exit 0).
    Reached,
    /// It ran but did not reach it, e.g. Ipopt did not converge (exit 2); it said why.
    NotReached,
    /// It was interrupted by Ctrl-C and wrote what it had (exit 130).
    Interrupted,
}

impl From<bool> for Outcome {
    fn from(reached: bool) -> Self {
        if reached {
            Outcome::Reached
        } else {
            Outcome::NotReached
        }
    }
}

/// Parses a positive, finite number of seconds no larger than the problem file's limit allows
/// (for `--time-limit`).
pub fn parse_seconds(text: &str) -> Result<f64, String> {
    let seconds: f64 = text.trim().parse().map_err(|_| format!("`{text}` is not a number of seconds"))?;
    gaitopt::problem::check_time_limit(seconds).map_err(|e| e.to_string())
}
