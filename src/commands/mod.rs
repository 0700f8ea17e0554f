//! One module per subcommand.

pub mod check_hardware;
pub mod log;
pub mod loop_jitter;
pub mod peer;
pub mod perceive;
pub mod perceive_picture;
pub mod replay;
pub mod run;
pub mod sim;
pub mod trees;

use crate::cli::Command;
use rosie_executive::Registry;
use std::process::ExitCode;

/// Every node kind `rosie` knows: the built-ins and the robot skills.
pub fn registry() -> Registry {
    let mut r = Registry::with_builtins();
    rosie_skills::register(&mut r).expect("the skills and the built-ins have distinct names");
    r
}

pub type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

pub fn dispatch(cmd: Command) -> Result<ExitCode> {
    match cmd {
        Command::Validate { files, doubles } => trees::validate(&files, doubles.as_deref()),
        Command::Show { file, tree, format } => trees::show(&file, tree.as_deref(), format),
        Command::Schema => trees::schema(),
        Command::Run(args) => run::run(args),
        Command::Log(cmd) => log::run(cmd),
        Command::Replay(args) => replay::run(args),
        Command::Perceive(args) => perceive::run(args),
        Command::Experiment(cmd) => crate::experiment::run(cmd),
        Command::Peer(cmd) => peer::run(cmd),
        Command::CheckHardware(args) => check_hardware::run(args),
        Command::LoopJitter(args) => loop_jitter::run(args),
        Command::Sim(cmd) => {
            sim::run(cmd)?;
            Ok(ExitCode::SUCCESS)
        }
    }
}
