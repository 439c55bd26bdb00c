//! `swathplan`: thin command-line glue over `swathplan-core`.
//!
//! Raw arguments become validated core settings before any work starts;
//! `main` only maps errors to exit codes (2 = bad input, 1 = internal
//! failure, 130 = cancelled) and one-line messages naming the input.
//!
//! Modules, dependencies one way: `failure` (a leaf) ← `args` (flags and
//! their conversion into core settings) ← `progress`, `io` (files in and
//! out) ← `commands::*` (one module per subcommand; `commands` itself holds
//! what several share) ← `main`.

mod args;
mod commands;
mod failure;
mod io;
mod progress;

use args::{Cli, Command};
use clap::Parser;
use std::process::ExitCode;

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
