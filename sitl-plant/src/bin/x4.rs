//! `x4`: the X-4 formation simulator and SITL swarm.

use clap::Parser;

/// Command line of the `x4` binary.
#[derive(Parser, Debug)]
#[command(
    name = "x4",
    version,
    about = "X-4 quadrotor formation: headless simulation and MAVLink SITL"
)]
struct Cli {}

fn main() {
    let _cli = Cli::parse();
}
