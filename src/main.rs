//! The `footstepnet` command-line tool: parses the command line and runs the command (each
//! command lives in its module under `src/cli/`).

mod cli;

use clap::Parser;
use cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    cli::restore_sigpipe();
    let cli = Cli::parse();
    cli::exit_code(match cli.command {
        Command::Env(args) => cli::env::run(args),
        Command::Train(args) => cli::train::run(args),
        Command::Eval(args) => cli::eval::run(args),
        Command::Plan(args) => cli::plan::run(args),
        Command::Forecast(args) => cli::forecast::run(args),
        Command::Ara(args) => cli::ara::run(args),
        Command::Generate(args) => cli::generate::run(args),
        Command::Experiment(args) => cli::experiments::run(args),
        Command::Calibrate(args) => cli::calibrate::run(args),
        Command::Export(args) => cli::export::run(args),
        Command::Bench(args) => cli::bench::run(args),
    })
}
