//! Fatigue: rainflow counting, S-N curves, Miner damage, corrosion effects on sections and
//! strength (METHOD.md §8, §9).

pub mod corrosion;
pub mod damage_table;
pub mod histogram;
pub mod miner;
pub mod rainflow;
pub mod sinks;
pub mod sn;
pub mod spectrum;
