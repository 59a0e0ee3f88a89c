//! The lensbench binary: a thin shell over the library.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    quiet_on_closed_pipe();
    match cli::run(cli::Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("lensbench: {}", message(&err));
            std::process::ExitCode::FAILURE
        }
    }
}

/// The error and its causes, each said once: a library error that already
/// quotes its source (`path: what`) is not followed by the same words.
fn message(err: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in err.chain() {
        let part = cause.to_string();
        if text.contains(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}

/// `lensbench analyze | head` ends quietly when `head` is done, as other
/// command-line tools do, instead of panicking on the closed pipe (Rust
/// ignores SIGPIPE, so every print would fail with an error).
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE at start-up,
    // before any thread exists, has no preconditions.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
