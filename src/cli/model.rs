//! `gaitopt model URDF --state state.json` (filled in by the model work).

use clap::Args;

/// Arguments of `gaitopt model`.
#[derive(Args)]
pub struct ModelArgs {
    /// The URDF file.
    pub urdf: std::path::PathBuf,
}

/// Runs the subcommand.
pub fn run(_args: &ModelArgs) -> anyhow::Result<()> {
    anyhow::bail!("not yet implemented")
}
