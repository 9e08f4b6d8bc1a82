//! The `reach` binary: parse the command line, install the logger, hand each subcommand
//! to its function in [`reach::commands`], print the error chain on failure.

use std::process::ExitCode;

use clap::Parser;

use reach::cli::Cli;

fn main() -> ExitCode {
    let cli = Cli::parse();
    fmu_host::logcap::init(cli.verbose);
    match reach::commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
