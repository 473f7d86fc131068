//! Random excitation fields: road roughness, wind spectra and coherence, stationary and
//! evolutionary multi-point wind synthesis, hurricane passage (METHOD.md §1, §5).
//!
//! Nothing here needs the bridge model: fields are generated at the points and times the caller
//! gives (deck stations, wheel tracks). One idea per module:
//!
//! * [`spectra`]: log-law profile, friction velocity, Kaimal / Panofsky / von Kármán spectra and
//!   Davenport coherence as pure functions. **All PSDs are one-sided, per Hz** (S(n), n in Hz).
//! * [`csd`]: the spectral-representation synthesiser (Deodatis 1996) for any real symmetric
//!   cross-spectral matrix S(n): factor tables, FFT plan, caller-owned workspace.
//! * [`stationary`]: the stationary u, w field along the deck (everyday wind).
//! * [`evolutionary`]: the non-stationary field of a hurricane passage, S(n, t) = S(n; Ū(t)).
//! * [`hurricane`]: Holland (1980) storm passing the site → Ū(t), θ(t) at deck height.
//! * [`recorded_track`]: a replayed storm's recorded track, interpolated in time.
//! * [`boundary_layer`]: roughness by upwind sector and the turbulence intensity of a passage.
//! * [`everyday`]: the everyday wind climate (Weibull by direction sector).
//! * [`road`]: road roughness profiles (both wheel tracks), fault, Paterson deterioration.
//!
//! Shared conventions: SI inside (m, s, m/s, Hz); directions are azimuths in degrees clockwise
//! from north, wind directions the direction the wind blows **from**. Plans, FFTs and factor
//! tables are built once and shared by `&` (all are `Send + Sync`); each sample writes into
//! caller-owned buffers with a caller-owned workspace and allocates nothing. Randomness only
//! through `&mut impl Rng`: the pipeline passes the realisation's stream of the right purpose
//! (`Road`, `EverydayWind`, `HurricaneField` with the event index as sub-stream).
//! What the coupled solver gets: road elevation and slope on a regular grid along each wheel
//! track ([`road::RoadProfile`]); u, w at deck nodes with Ū(t), θ(t)
//! ([`hurricane::Passage`]); and, for modal buffeting forces, the generic synthesiser
//! [`csd::Synthesizer`] over any [`csd::CrossSpectralMatrix`] (e.g. S_QQ = ΦᵀS_FFΦ).

pub mod boundary_layer;
pub mod csd;
pub mod everyday;
pub mod evolutionary;
pub mod hurricane;
pub mod recorded_track;
pub mod road;
pub mod spectra;
pub mod stationary;

/// Bad parameters for a field kernel. Each variant names the offending value and the allowed
/// range. The study resolver checks user input first and reports key paths; these errors are
/// the kernels' own guard (reachable from direct library use).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FieldError {
    #[error("{name} = {value}: {allowed}")]
    OutOfRange {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    #[error("{name}: {count} given; {allowed}")]
    Count {
        name: &'static str,
        count: usize,
        allowed: &'static str,
    },
    #[error(
        "time step {dt_s} s cannot carry the cut-off frequency {cutoff_hz} Hz: the sampling theorem needs dt < 1/(2 f_cut) = {limit_s} s"
    )]
    Aliasing {
        dt_s: f64,
        cutoff_hz: f64,
        limit_s: f64,
    },
    #[error(
        "spacing {dx_m} m cannot carry the wavenumber cut-off {n2_cycle_per_m} cycle/m: the sampling theorem needs dx < 1/(2 n2) = {limit_m} m"
    )]
    SpatialAliasing {
        dx_m: f64,
        n2_cycle_per_m: f64,
        limit_m: f64,
    },
    #[error(
        "the record ({record} samples) is longer than the simulation period ({period} samples): the field would repeat itself"
    )]
    RecordLongerThanPeriod { record: usize, period: usize },
    #[error("points must be strictly increasing along the deck: x[{index}] = {x_m} m")]
    Unsorted { index: usize, x_m: f64 },
    #[error(
        "cross-spectral matrix not positive semi-definite at {frequency_hz} Hz (pivot {pivot} at row {row})"
    )]
    NotSemiDefinite {
        frequency_hz: f64,
        row: usize,
        pivot: f64,
    },
    #[error("buffer `{name}` has length {len}; {expected} needed")]
    Buffer {
        name: &'static str,
        len: usize,
        expected: usize,
    },
}

/// `v` finite and > 0, else [`FieldError::OutOfRange`].
pub fn positive(name: &'static str, v: f64) -> Result<f64, FieldError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(FieldError::OutOfRange {
            name,
            value: v,
            allowed: "must be a finite number > 0",
        })
    }
}

/// `v` finite and ≥ 0, else [`FieldError::OutOfRange`].
pub fn non_negative(name: &'static str, v: f64) -> Result<f64, FieldError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(FieldError::OutOfRange {
            name,
            value: v,
            allowed: "must be a finite number ≥ 0",
        })
    }
}

/// Check a caller-provided buffer length.
pub(crate) fn check_len(name: &'static str, len: usize, expected: usize) -> Result<(), FieldError> {
    if len == expected {
        Ok(())
    } else {
        Err(FieldError::Buffer {
            name,
            len,
            expected,
        })
    }
}

#[cfg(test)]
pub(crate) mod oracle;

#[cfg(test)]
mod tests {
    /// The shared plans can go to rayon workers: they are `Send + Sync`.
    #[test]
    fn plans_are_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<super::csd::Synthesizer>();
        check::<super::csd::SpectralFactor>();
        check::<super::stationary::StationaryWind>();
        check::<super::evolutionary::EvolutionaryWind>();
        check::<super::road::RoadSynthesizer>();
    }
}
