//! The `swarmfield` command-line tool: a thin layer over the `swarmfield` library.

mod below_home;
mod cli;
mod commands;
mod exit;
mod output;
mod progress;
mod table;
mod test_hook;
mod viz;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    if let Err(e) = output::install_interrupt_handler() {
        eprintln!("warning: {e:#}");
    }
    let result = match cli.command {
        cli::Command::Run(args) => commands::run::run(&args),
        cli::Command::Compare(args) => commands::compare::run(&args),
        cli::Command::Validate(args) => commands::validate::run(&args),
        cli::Command::Bench(args) => commands::bench::run(&args),
        cli::Command::Gen(args) => commands::generate::run(&args),
        cli::Command::Sweep(args) => commands::sweep::run(&args),
        cli::Command::Report(args) => commands::report::run(&args),
        cli::Command::View(args) => commands::view::run(&args),
        cli::Command::Export(args) => commands::export::run(&args),
    };
    exit::finish(result)
}
