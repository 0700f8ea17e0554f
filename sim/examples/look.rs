//! `rosie sim ...` without the rosie binary: the same commands (src/commands/sim.rs), for
//! working on the simulator alone. `cargo run -p rosie-sim --example look -- frame --object shower_gel`

#[path = "../../src/commands/sim.rs"]
mod sim_command;

/// The binary's stdout handling, which the commands print through (only part of it is used here).
#[allow(dead_code, unused_imports, unused_macros)]
#[path = "../../src/output.rs"]
mod output;

use clap::Parser;

#[derive(Parser, Debug)]
#[command(name = "look", about = "Look at the simulated world")]
struct Cli {
    #[command(subcommand)]
    command: sim_command::SimCommand,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    sim_command::run(Cli::parse().command)
}
