//! The lensbench binary: a thin shell over the library.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    match cli::run(cli::Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("lensbench: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
