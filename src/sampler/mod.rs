//! Per-realisation draws: hurricane hazard, traffic, corrosion and resistance (METHOD.md §6, §7,
//! §9), and the historical hurricane record the site hazard is estimated from (`hurdat2`,
//! `site_hazard`), with the `hurdat2_site` storm model resampled from it and the
//! return-period statistics of sampled storms (`return_period`) and a non-stationary climate
//! over the service life (`climate`). Each draw takes the realisation's stream of its own purpose
//! (`random::Purpose`), so a change in one model leaves the others' draws unchanged.

pub mod climate;
pub mod corrosion;
pub mod dist;
pub mod hazard;
pub mod hurdat2;
pub mod hurdat2_site;
pub mod recorded_tracks;
pub mod resistance;
pub mod return_period;
pub mod site_hazard;
pub mod traffic;

pub use self::dist::Scalar;
