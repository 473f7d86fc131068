//! Vehicle models, the library of vehicle types and traffic streams (METHOD.md §2, §7).
//!
//! * [`model`]: a vehicle as M, C, K of its physical DOFs plus contact points (paper eq. 2, 3).
//! * [`library`]: moving force, moving mass, sprung mass, quarter car, two-axle truck and car,
//!   the HS20-44 11-DOF tractor–semitrailer; parameters in `data/vehicles/*.toml`.
//! * [`traffic`]: Poisson arrivals per lane with class, gross weight and speed draws.
//! * [`storm_traffic`]: open, restricted or closed over a hurricane passage (METHOD.md §6).

pub mod library;
pub mod model;
pub mod storm_traffic;
pub mod traffic;

pub use self::library::{Builtin, G_MPS2, VehicleSpec};
pub use self::model::{AeroMaps, ContactLaw, ContactPoint, Vehicle};
pub use self::traffic::{
    Arrival, ClassSpec, Direction, Distribution, LaneSpec, Wander, sample_window,
};

/// A vehicle definition or traffic description that cannot be used (exit status 2).
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    #[error("vehicle `{vehicle}`: {what}: {why}")]
    Invalid {
        vehicle: String,
        what: String,
        why: String,
    },
    #[error("vehicle file {origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("unknown vehicle `{name}`; the library has: {known}")]
    Unknown { name: String, known: String },
    #[error("traffic: {what} = {value}: {allowed}")]
    Traffic {
        what: String,
        value: String,
        allowed: String,
    },
}
