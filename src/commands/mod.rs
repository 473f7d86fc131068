//! Command handlers: turn parsed arguments into library calls and print summaries.

pub mod check;
pub mod crossing;
pub mod hazard;
pub mod merge;
pub mod modes;
pub mod rainflow;
pub mod road;
pub mod run;
pub mod wind;

use crate::cli::{Cli, Command};
use stormlife::Result;

/// Options every command shares.
#[derive(Debug, Clone, Copy)]
pub struct Global {
    pub quiet: bool,
}

pub fn dispatch(cli: Cli) -> Result<()> {
    let global = Global { quiet: cli.quiet };
    match cli.command {
        Command::Run(args) => run::execute(args, global),
        Command::Check(args) => check::execute(args, global),
        Command::Rainflow(args) => rainflow::execute(args, global),
        Command::Wind(args) => wind::execute(args, global),
        Command::Road(args) => road::execute(args, global),
        Command::Modes(args) => modes::execute(args, global),
        Command::Crossing(args) => crossing::execute(args, global),
        Command::Merge(args) => merge::execute(args, global),
        Command::Hazard(args) => hazard::execute(args, global),
    }
}
