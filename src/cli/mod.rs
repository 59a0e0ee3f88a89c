//! The headless command line: `analyze` (and, until the desktop app exists,
//! the default command).

mod analyze;

use clap::{Parser, Subcommand};

/// lensbench: see how a real camera lens behaves.
#[derive(Debug, Parser)]
#[command(name = "lensbench", version, about)]
pub struct Cli {
    /// What to do; with none, analyse the default lens.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// First-order data, chief rays, distortion, spot and colour of a lens.
    Analyze(analyze::AnalyzeArgs),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Analyze(args)) => analyze::run(&args),
        None => analyze::run(&analyze::AnalyzeArgs::default()),
    }
}
