//! `rosie`: validate, inspect and run behaviour-tree missions.

mod account;
mod backend;
mod cli;
mod commands;
mod experiment;
mod log_time;
mod mission_log;
mod output;
mod robot_description;
mod stop_flag;
mod wall_steps;

use clap::Parser;
use output::errln;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    cli::init_logging(cli.verbose);
    let result = commands::dispatch(cli.command).and_then(|code| {
        output::flush()?;
        Ok(code)
    });
    match result {
        Ok(code) => code,
        // The reader closed stdout (`rosie show t.yaml | head -1`): it has what it wanted.
        Err(e) if output::is_closed(&*e) => ExitCode::SUCCESS,
        Err(e) => {
            errln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
