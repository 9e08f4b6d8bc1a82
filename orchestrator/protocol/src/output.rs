//! Where a command's messages go, chosen once in the CLI glue (`reach`'s `Cli::ctx`) and
//! handed down: progress bars and messages on stderr when it is a terminal, messages
//! only when it is not (a log), nothing but errors (and a command's one result line on
//! stdout) with `--quiet`.

use std::fmt::Display;
use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};

/// The output sink of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// stderr is a terminal: messages and progress bars.
    Bar,
    /// stderr is not a terminal: messages, no progress bars.
    Log,
    /// `--quiet`: errors only.
    Quiet,
}

impl Output {
    /// The sink for `--quiet` and this process's stderr.
    pub fn new(quiet: bool) -> Output {
        if quiet {
            Output::Quiet
        } else if std::io::stderr().is_terminal() {
            Output::Bar
        } else {
            Output::Log
        }
    }

    pub fn is_quiet(self) -> bool {
        self == Output::Quiet
    }

    /// A message line on stderr (none when quiet).
    pub fn say(self, msg: impl Display) {
        if !self.is_quiet() {
            eprintln!("{msg}");
        }
    }

    /// A warning on stderr, `warning: ` first: shown even when quiet (`--quiet` keeps errors
    /// and warnings).
    pub fn warn(self, msg: impl Display) {
        eprintln!("warning: {msg}");
    }

    /// A command's result line: on stderr as `verbose`, or on stdout as `quiet` (the one
    /// line a quiet run prints).
    pub fn result(self, verbose: impl Display, quiet: impl Display) {
        if self.is_quiet() {
            println!("{quiet}");
        } else {
            eprintln!("{verbose}");
        }
    }

    /// A progress bar over `total` with this template (hidden unless [`Output::Bar`]).
    pub fn bar(self, total: u64, template: &str) -> ProgressBar {
        if self != Output::Bar {
            return ProgressBar::hidden();
        }
        let pb = ProgressBar::new(total);
        pb.set_style(ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()));
        pb
    }
}

/// What every command is given besides its own options.
#[derive(Debug, Clone, Copy)]
pub struct Ctx {
    pub out: Output,
    /// `--fmu-log`: the FMUs' logging on.
    pub fmu_log: bool,
}
