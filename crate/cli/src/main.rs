//! `swathplan`: thin command-line glue over `swathplan-core`.
//!
//! Raw arguments become validated core settings before any work starts;
//! `main` only maps errors to exit codes (2 = bad input, 1 = internal
//! failure, 130 = cancelled) and one-line messages naming the input.

mod args;
mod commands;
mod io;
mod progress;

use args::{Cli, Command};
use clap::Parser;
use std::process::ExitCode;

/// A failure with its exit code and a one-line message.
#[derive(Debug)]
pub struct Failure {
    pub code: u8,
    pub message: String,
}

impl Failure {
    pub fn input(message: impl Into<String>) -> Self {
        Failure {
            code: 2,
            message: message.into(),
        }
    }
    pub fn internal(message: impl Into<String>) -> Self {
        Failure {
            code: 1,
            message: message.into(),
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // One line: clap's own first line plus where to look.
            let text = e.render().to_string();
            let first = text
                .lines()
                .next()
                .unwrap_or("invalid arguments")
                .trim_start_matches("error: ");
            eprintln!("error: {first} (see 'swathplan --help')");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Plan(a) => commands::plan::run_plan(&a),
        Command::Demo(a) => commands::plan::run_demo(&a),
        Command::Compare(a) => commands::compare::run_compare(&a),
        Command::Evaluate(a) => commands::evaluate::run_evaluate(&a),
        Command::Infill(a) => commands::plan::run_infill(&a),
        Command::Scene(a) => commands::scene::run_scene(&a),
        Command::Export(a) => commands::export::run_export(&a),
        Command::Capabilities(a) => commands::capabilities::run_capabilities(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
