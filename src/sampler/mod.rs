//! Per-realisation draws: hurricane hazard, traffic, corrosion and resistance (METHOD.md §6, §7,
//! §9), and the historical hurricane record the site hazard is estimated from (`hurdat2`,
//! `site_hazard`). Each draw takes the realisation's stream of its own purpose
//! (`random::Purpose`), so a change in one model leaves the others' draws unchanged.

pub mod corrosion;
pub mod dist;
pub mod hazard;
pub mod hurdat2;
pub mod resistance;
pub mod site_hazard;
pub mod traffic;

pub use self::dist::Scalar;
