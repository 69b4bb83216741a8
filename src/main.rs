//! `biopilot` command-line tool. See `biopilot --help`.
use clap::Parser;

mod cli;

fn main() -> std::process::ExitCode {
    // A closed stdout (`biopilot ... --json | head`) ends the program as it ends `cat` or
    // `grep`: by SIGPIPE, silently, exit status 141 in a shell. Rust ignores SIGPIPE by
    // default, which turned the closed pipe into a panic in `println!` (issue 17).
    // SAFETY: restoring the default disposition of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = cli::Cli::parse();
    match cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::from(1)
        }
    }
}
