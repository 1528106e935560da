//! `gaitopt animate SOLUTION -o FILE.svg|.html`: an animation of a solution for any browser.

use std::path::PathBuf;

use clap::Args;

use gaitopt::report::animate::{write, AnimationOptions};
use gaitopt::solution::SolutionFile;

/// Arguments of `gaitopt animate`.
#[derive(Args)]
pub struct AnimateArgs {
    /// The solution file.
    pub solution: PathBuf,
    /// The animation: `.svg` (animated SVG) or `.html` (a page holding it).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Strides shown before it starts over.
    #[arg(long, default_value_t = 4)]
    pub strides: usize,
    /// How many times slower than real time it plays.
    #[arg(long, default_value_t = 5.0)]
    pub slowdown: f64,
}

/// Runs the subcommand.
pub fn run(args: &AnimateArgs) -> anyhow::Result<bool> {
    if args.strides == 0 || !(args.slowdown.is_finite() && args.slowdown > 0.0) {
        anyhow::bail!("--strides must be at least 1 and --slowdown positive");
    }
    let solution = SolutionFile::load(&args.solution)?;
    let options = AnimationOptions { strides: args.strides, slowdown: args.slowdown, ..AnimationOptions::default() };
    let frames = write(&args.solution, &solution, &args.output, &options)?;
    println!("wrote {} ({frames} frames)", args.output.display());
    Ok(true)
}
