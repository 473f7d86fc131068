//! The executor: the run loop every study kind shares ([`runner`]: blocks of realisations in
//! parallel, ordered reduction), the run folder and its finished blocks ([`blocks`]), the
//! assembly of the final tables from the blocks that a run, `--resume` and `merge` share
//! ([`assemble`]), the life-cycle tables both kinds write ([`tables`]) and the
//! `--annual` output choice ([`annual_summary`]).
//!
//! The modules here name the pipeline's other modules as their siblings (`super::measured`,
//! `super::library_cache`): the imports below.

pub mod annual_summary;
pub(in crate::pipeline) mod assemble;
pub mod blocks;
pub mod order_statistics;
pub mod runner;
pub(in crate::pipeline) mod tables;

use super::{BLOCK_SIZE, OUTPUT_NAMES, conditions, library_cache, measured};
