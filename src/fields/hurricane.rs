//! A hurricane passing the site: mean speed Ū(t) and direction θ(t) at deck height.
//!
//! Governing model (METHOD.md §5–6):
//! * Gradient wind, Holland (1980) gradient-wind profile (pressure profile p = p_c + Δp exp(−(R_max/r)^B)):
//!   V_g(r) = √[(B/ρ)(R_max/r)^B Δp e^{−(R_max/r)^B} + (r f/2)²] − r|f|/2,
//!   f = 2Ω sin φ (Coriolis), ρ = air density (default 1.15 kg/m³, Holland 1980 §2).
//!   Cyclostrophic peak at r = R_max: V = √(BΔp/(ρe)).
//! * Geometry: a straight track with heading H (direction of motion, degrees clockwise from
//!   north) at translation speed V_t; t = 0 at closest approach; closest approach d signed,
//!   d > 0 when the site is on the right of the track (the stronger side in the northern
//!   hemisphere). Site-relative storm centre c(t) = −d n̂ + V_t t ĥ with ĥ = (sin H, cos H)
//!   (east, north) and n̂ = (cos H, −sin H) the right-hand normal. Or, for a replayed storm
//!   ([`Storm::track`]), the recorded track: c(t), the velocity (its speed V_t and direction ĥ)
//!   and Δp, R_max, B interpolated in time ([`super::recorded_track`]); the straight track's
//!   fields then describe the storm at closest approach only.
//! * Direction: cyclonic rotation (counter-clockwise in the northern hemisphere, clockwise in
//!   the southern) turned inward by the inflow angle α: constant, or Phadke et al. (2003):
//!   α = 10°(1 + r/R_max) for r < R_max, 20° + 25°(r/R_max − 1) up to 1.2 R_max, 25° beyond.
//! * Surface wind: V_s = K_s V_g(r) (gradient → 10 m, 1-min sustained over water; K_s default
//!   0.9, Franklin, Black & Valde 2003 mean eyewall ratio; stormwindmodel uses 0.9 near the
//!   core) plus the translation asymmetry of Phadke et al. (2003) eq. 12: the vector
//!   V_t ĥ · R_max r/(R_max² + r²) (½V_t at R_max) — or none.
//! * 1-min → 10-min mean: × 0.93 (WMO 2010, Harper, Kepert & Ginger, "at sea" conversion).
//! * 10 m → deck height z: log law with z0 over water (Simiu & Scanlan 1996 §2.2); with
//!   roughness sectors ([`super::boundary_layer`]) the z0 upwind of each sample's direction,
//!   under the same gradient wind (× [`terrain_speed_ratio`] at deck height).
//! * Component normal to the bridge axis (azimuth A): Ū |sin(θ − A)|, θ the direction the
//!   wind blows **from** (meteorological, degrees clockwise from north).
//!
//! * Sampling: the wind vector (v_x, v_y) is evaluated every [`FIELD_STEP_S`] (or every
//!   sample, if the passage step is coarser) and interpolated between by the four-point
//!   Lagrange cubic through the nodes either side; the speed, direction and normal component
//!   follow from the interpolated vector at every sample. The field changes on the time scale
//!   r/V_t (≳ 10³ s), so the O(h⁴) error of the cubic is ~1e-9 of the speed; at the kinks of
//!   Phadke's piecewise-linear inflow angle (r = R_max, 1.2 R_max) it is O(h) in the angle
//!   over one interval (test `passage_interpolation_matches_direct_field`).
//!
//! The Saffir–Simpson category of a storm refers to its peak 1-min 10 m wind, which (with the
//! Phadke asymmetry) is V_sym,max + ½V_t; [`PassageModel::storm_for_peak`] inverts that.

use super::boundary_layer::{BoundaryLayer, terrain_speed_ratio};
use super::recorded_track::RecordedTrack;
use super::spectra::log_law_speed;
use super::{FieldError, non_negative, positive};

/// Earth's rotation rate Ω (rad/s).
pub const EARTH_ROTATION_RAD_S: f64 = 7.292_115e-5;

/// Coriolis parameter f = 2Ω sin φ (1/s).
pub fn coriolis(latitude_deg: f64) -> f64 {
    2.0 * EARTH_ROTATION_RAD_S * latitude_deg.to_radians().sin()
}

/// Holland (1980) gradient wind speed (m/s) at radius `r_m`.
pub fn holland_gradient_wind(
    r_m: f64,
    rmax_m: f64,
    b: f64,
    pressure_deficit_pa: f64,
    air_density: f64,
    coriolis: f64,
) -> f64 {
    if r_m <= 0.0 {
        return 0.0;
    }
    let x = (rmax_m / r_m).powf(b);
    let rf = 0.5 * r_m * coriolis.abs();
    ((b / air_density) * x * pressure_deficit_pa * (-x).exp() + rf * rf).sqrt() - rf
}

/// Pressure deficit Δp (Pa) that makes the Holland gradient wind at R_max equal `vmax_g_mps`:
/// (V + R f/2)² − (R f/2)² = BΔp/(ρe) (Holland 1980 gradient wind at r = R_max).
pub fn pressure_deficit_for_peak(
    vmax_g_mps: f64,
    rmax_m: f64,
    b: f64,
    air_density: f64,
    coriolis: f64,
) -> f64 {
    let rf = 0.5 * rmax_m * coriolis.abs();
    air_density * std::f64::consts::E * ((vmax_g_mps + rf).powi(2) - rf * rf) / b
}

/// Radius of maximum wind (km), Willoughby, Darling & Rahn (2006) eq. 7a:
/// R_max = 46.4 exp(−0.0155 V_max,G + 0.0169 φ), V_max,G gradient-level 1-min wind (m/s).
pub fn willoughby_rmax_km(vmax_g_mps: f64, latitude_deg: f64) -> f64 {
    46.4 * (-0.0155 * vmax_g_mps + 0.0169 * latitude_deg.abs()).exp()
}

/// Holland B from R_max (km) and latitude: B = 1.881 − 0.00557 R_max − 0.01295 φ.
/// METHOD.md attributes it to Vickery & Wadhera (2008), marked "recalled". Checked: public
/// tropical-cyclone codes carry this exact regression as Powell et al. (2005) (the Vickery &
/// Wadhera 2008 paper fits B to a dimensionless √A instead); the coefficients are as recalled.
pub fn holland_b_powell(rmax_km: f64, latitude_deg: f64) -> f64 {
    1.881 - 0.00557 * rmax_km - 0.01295 * latitude_deg.abs()
}

/// The inflow-angle model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inflow {
    /// A constant angle (degrees).
    Constant { angle_deg: f64 },
    /// Phadke et al. (2003) over water: 10(1 + r/R) below R_max, 20 + 25(r/R − 1) to 1.2 R, 25.
    Phadke2003,
}

impl Inflow {
    pub fn angle_deg(&self, r_m: f64, rmax_m: f64) -> f64 {
        match *self {
            Self::Constant { angle_deg } => angle_deg,
            Self::Phadke2003 => {
                let q = r_m / rmax_m;
                if q < 1.0 {
                    10.0 * (1.0 + q)
                } else if q < 1.2 {
                    20.0 + 25.0 * (q - 1.0)
                } else {
                    25.0
                }
            }
        }
    }
}

/// The translation asymmetry model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Asymmetry {
    /// No translation component (symmetric vortex).
    None,
    /// Phadke et al. (2003) eq. 12: add V_t ĥ · R_max r/(R_max² + r²).
    Phadke2003,
}

impl Asymmetry {
    /// The fraction of V_t added at radius r.
    pub fn fraction(&self, r_m: f64, rmax_m: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Phadke2003 => rmax_m * r_m / (rmax_m * rmax_m + r_m * r_m),
        }
    }
}

/// One storm as it passes the site.
#[derive(Debug, Clone, PartialEq)]
pub struct Storm {
    /// Central pressure deficit Δp (Pa).
    pub pressure_deficit_pa: f64,
    /// Radius of maximum wind R_max (m).
    pub rmax_m: f64,
    /// Holland B (1).
    pub holland_b: f64,
    /// Translation speed V_t (m/s).
    pub translation_speed_mps: f64,
    /// Heading (direction of motion), degrees clockwise from north.
    pub heading_deg: f64,
    /// Closest approach d (m), > 0 with the site on the right of the track.
    pub closest_approach_m: f64,
    /// The recorded track the storm follows (historical replay); `None`: the straight track
    /// of the fields above.
    pub track: Option<std::sync::Arc<RecordedTrack>>,
}

/// The Holland field is evaluated on a clock of this step (or every sample, if the passage
/// step is coarser) and interpolated in between (module doc).
pub const FIELD_STEP_S: f64 = 4.0;

/// The clock (s) of [`PassageModel::peak_surface_speed`]'s scan before its refinement: the
/// speed at the site changes on the scale R_max/V_t ≳ 10³ s, so a 60-s clock brackets its peak.
pub const PEAK_SCAN_STEP_S: f64 = 60.0;

/// Span (s), centred on closest approach, searched for a storm's wind-set window
/// ([`PassageModel::wind_window`]): *assumed* long enough; at the median translation speed
/// (6 m/s) it is 1,040 km of track, and a window that would reach past it is clipped to it.
pub const WINDOW_SEARCH_S: f64 = 48.0 * 3600.0;

/// A wind-set window lasts a whole number of these (s), padded equally on both sides: the
/// storm forcings are built once per window length (*assumed*; a compromise between the
/// padding, at most this per storm, and the number of forcings built per run).
pub const WINDOW_QUANTUM_S: f64 = 1800.0;

/// The per-storm constants of the wind at the site: ĥ and n̂ (east, north), f, the sense of
/// rotation, and the last inflow angle (degrees) with its cosine and sine.
struct Track {
    heading: (f64, f64),
    normal: (f64, f64),
    coriolis: f64,
    sign: f64,
    inflow: (f64, f64, f64),
    /// The recorded track's node of the previous evaluation ([`RecordedTrack::at`]).
    cursor: usize,
}

/// Site and conversions: everything but the storm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassageModel {
    pub latitude_deg: f64,
    /// Air density ρ in the Holland profile (kg/m³).
    pub air_density: f64,
    /// Gradient → 10 m 1-min sustained surface wind ratio K_s.
    pub surface_ratio: f64,
    /// 1-min → 10-min mean factor (0.93, WMO).
    pub ten_minute_factor: f64,
    /// Roughness length over water z0 (m).
    pub z0_m: f64,
    /// Deck height above the water (m).
    pub deck_height_m: f64,
    /// Bridge axis azimuth A (degrees clockwise from north).
    pub bridge_axis_deg: f64,
    pub inflow: Inflow,
    pub asymmetry: Asymmetry,
    /// Roughness by upwind sector and the turbulence-intensity relation
    /// ([`super::boundary_layer`]; [`BoundaryLayer::NONE`]: z0 over water all round).
    pub boundary_layer: BoundaryLayer,
}

/// The mean wind at the site along one passage, sampled every `dt_s` from `start_s` (time
/// relative to closest approach).
#[derive(Debug, Clone, PartialEq)]
pub struct Passage {
    pub dt_s: f64,
    pub start_s: f64,
    /// 1-min sustained wind at 10 m (m/s).
    pub speed_10m_1min_mps: Vec<f64>,
    /// 10-min mean speed Ū at deck height (m/s).
    pub mean_speed_mps: Vec<f64>,
    /// Direction θ the wind blows from (degrees clockwise from north, 0–360).
    pub direction_deg: Vec<f64>,
    /// Component of Ū normal to the bridge axis, Ū |sin(θ − A)| (m/s).
    pub normal_speed_mps: Vec<f64>,
}

impl Passage {
    pub fn len(&self) -> usize {
        self.mean_speed_mps.len()
    }

    pub fn is_empty(&self) -> bool {
        self.mean_speed_mps.is_empty()
    }

    pub fn time_s(&self, p: usize) -> f64 {
        self.start_s + p as f64 * self.dt_s
    }

    /// Time (s) with the deck-height mean speed at or above `threshold_mps`.
    pub fn duration_above_s(&self, threshold_mps: f64) -> f64 {
        self.mean_speed_mps
            .iter()
            .filter(|&&u| u >= threshold_mps)
            .count() as f64
            * self.dt_s
    }
}

/// Traffic rules during a storm (METHOD.md §6): high-profile vehicles restricted from
/// `restrict_mps`, the bridge closed from `close_mps` (sustained mean at deck height).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrafficThresholds {
    pub restrict_mps: f64,
    pub close_mps: f64,
}

impl Default for TrafficThresholds {
    /// METHOD.md §6: high-profile vehicles restricted from 35 mph (15.6 m/s), the bridge
    /// closed from 40 mph (17.9 m/s) sustained.
    fn default() -> Self {
        Self {
            restrict_mps: 15.6,
            close_mps: 17.9,
        }
    }
}

impl PassageModel {
    /// Check the model's parameters.
    pub fn validate(&self) -> Result<(), FieldError> {
        if !(self.latitude_deg.is_finite()
            && self.latitude_deg.abs() <= 60.0
            && self.latitude_deg.abs() >= 1.0)
        {
            return Err(FieldError::OutOfRange {
                name: "latitude (deg)",
                value: self.latitude_deg,
                allowed: "allowed range is 1 to 60 degrees north or south",
            });
        }
        positive("air density", self.air_density)?;
        positive("surface ratio", self.surface_ratio)?;
        positive("10-min factor", self.ten_minute_factor)?;
        positive("z0 (m)", self.z0_m)?;
        let z0_max = self
            .boundary_layer
            .sectors
            .map_or(self.z0_m, |s| s.max_z0_m().max(self.z0_m));
        if self.deck_height_m.is_nan() || self.deck_height_m <= 10.0 * z0_max {
            return Err(FieldError::OutOfRange {
                name: "deck height (m)",
                value: self.deck_height_m,
                allowed: "must exceed 10 z0 of the site and of every roughness sector (log law)",
            });
        }
        Ok(())
    }

    /// Scale a passage's synthesised fluctuations, laid out `[component * steps + step]` and
    /// drawn with the log law over `z0_synth_m`, to the boundary layer's turbulence of the
    /// upwind sector at every step ([`BoundaryLayer::scale`] at deck height; a no-op without a
    /// boundary layer). The nodal u and w, or the modal X.
    pub fn scale_turbulence(&self, passage: &Passage, z0_synth_m: f64, values: &mut [f64]) {
        self.boundary_layer.scale(
            &passage.mean_speed_mps,
            &passage.direction_deg,
            self.deck_height_m,
            z0_synth_m,
            coriolis(self.latitude_deg),
            values,
        );
    }

    /// 10-min mean at deck height per unit 1-min 10 m speed: 0.93 × ln(z/z0)/ln(10/z0).
    pub fn deck_factor(&self) -> f64 {
        self.ten_minute_factor * log_law_speed(1.0, 10.0, self.deck_height_m, self.z0_m)
    }

    /// The storm whose peak 1-min 10 m wind is `peak_mps` with this model: the symmetric
    /// surface peak is peak − ½V_t with Phadke asymmetry (its maximum added speed), the
    /// gradient peak V_max,G = that / K_s, and Δp from [`pressure_deficit_for_peak`].
    pub fn pressure_deficit_for(
        &self,
        peak_mps: f64,
        rmax_m: f64,
        b: f64,
        translation_speed_mps: f64,
    ) -> f64 {
        let added = self.asymmetry.fraction(rmax_m, rmax_m) * translation_speed_mps;
        let vg = ((peak_mps - added) / self.surface_ratio).max(0.0);
        pressure_deficit_for_peak(vg, rmax_m, b, self.air_density, coriolis(self.latitude_deg))
    }

    /// Gradient-level peak 1-min wind V_max,G (m/s) for a surface peak `peak_mps`.
    pub fn gradient_peak(&self, peak_mps: f64, rmax_m: f64, translation_speed_mps: f64) -> f64 {
        let added = self.asymmetry.fraction(rmax_m, rmax_m) * translation_speed_mps;
        ((peak_mps - added) / self.surface_ratio).max(0.0)
    }

    /// Surface (10 m, 1-min) wind vector (east, north) in m/s at the site at time `t_s`.
    pub fn surface_wind(&self, storm: &Storm, t_s: f64) -> (f64, f64) {
        self.wind_on_track(storm, &mut self.track(storm), t_s)
    }

    /// The constants of one storm's track (module doc's geometry).
    fn track(&self, storm: &Storm) -> Track {
        let (sin_h, cos_h) = storm.heading_deg.to_radians().sin_cos();
        Track {
            heading: (sin_h, cos_h),
            normal: (cos_h, -sin_h),
            coriolis: coriolis(self.latitude_deg),
            sign: if self.latitude_deg >= 0.0 { 1.0 } else { -1.0 },
            inflow: (f64::NAN, 1.0, 0.0),
            cursor: 0,
        }
    }

    /// [`Self::surface_wind`] with the track's constants computed once (and the inflow angle's
    /// cosine and sine reused while the angle is unchanged, as beyond 1.2 R_max).
    fn wind_on_track(&self, storm: &Storm, track: &mut Track, t_s: f64) -> (f64, f64) {
        // Site relative to the centre s = −c(t), the centre's velocity and the vortex.
        let (sx, sy, (vt, hx, hy), dp, rmax, b) = match &storm.track {
            None => {
                let ((hx, hy), (nx, ny)) = (track.heading, track.normal);
                let vt = storm.translation_speed_mps;
                // Straight track: s = d n̂ − V_t t ĥ.
                (
                    storm.closest_approach_m * nx - vt * t_s * hx,
                    storm.closest_approach_m * ny - vt * t_s * hy,
                    (vt, hx, hy),
                    storm.pressure_deficit_pa,
                    storm.rmax_m,
                    storm.holland_b,
                )
            }
            Some(recorded) => {
                let n = recorded.at(t_s, &mut track.cursor);
                let vt = n.speed_mps();
                let (vx, vy) = n.velocity_mps;
                let h = if vt > 0.0 {
                    (vx / vt, vy / vt)
                } else {
                    (0.0, 0.0)
                };
                (
                    -n.east_m,
                    -n.north_m,
                    (vt, h.0, h.1),
                    n.pressure_deficit_pa,
                    n.rmax_m,
                    n.holland_b,
                )
            }
        };
        let r = (sx * sx + sy * sy).sqrt();
        if r < 1.0 {
            return (0.0, 0.0);
        }
        let vg = holland_gradient_wind(r, rmax, b, dp, self.air_density, track.coriolis);
        let vs = self.surface_ratio * vg;
        let (rx, ry) = (sx / r, sy / r);
        // Cyclonic tangential direction: ẑ × r̂ (counter-clockwise) in the north.
        let (tx, ty) = (-ry * track.sign, rx * track.sign);
        let alpha_deg = self.inflow.angle_deg(r, rmax);
        if alpha_deg != track.inflow.0 {
            let (sin, cos) = alpha_deg.to_radians().sin_cos();
            track.inflow = (alpha_deg, cos, sin);
        }
        let (_, cos_a, sin_a) = track.inflow;
        let (ex, ey) = (cos_a * tx - sin_a * rx, cos_a * ty - sin_a * ry);
        // Phadke's translation term along the centre's velocity V_t ĥ.
        let a = self.asymmetry.fraction(r, rmax) * vt;
        (vs * ex + a * hx, vs * ey + a * hy)
    }

    /// The largest 1-min 10 m surface speed |V(t)| (m/s) at the site over `duration_s` centred
    /// on closest approach: the field on a [`PEAK_SCAN_STEP_S`] clock, the largest sample refined
    /// by golden-section search (Kiefer 1953) over the two steps around it. Allocation-free; the
    /// return-period table (`stormlife hazard`) calls it once per sampled storm. The deck-height
    /// 10-min mean of [`Self::passage`] is [`Self::deck_factor`] times this speed.
    pub fn peak_surface_speed(&self, storm: &Storm, duration_s: f64) -> f64 {
        let mut track = self.track(storm);
        let mut speed = |t: f64| {
            let (vx, vy) = self.wind_on_track(storm, &mut track, t);
            (vx * vx + vy * vy).sqrt()
        };
        let half = 0.5 * duration_s.max(0.0);
        let steps = ((2.0 * half / PEAK_SCAN_STEP_S).ceil() as usize).max(1);
        let h = 2.0 * half / steps as f64;
        let (mut k_max, mut v_max) = (0, speed(-half));
        for k in 1..=steps {
            let v = speed(-half + k as f64 * h);
            if v > v_max {
                (k_max, v_max) = (k, v);
            }
        }
        if h == 0.0 {
            return v_max;
        }
        // Golden-section search for the maximum on [t_k − h, t_k + h] ∩ the window.
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let mut lo = (-half + (k_max as f64 - 1.0) * h).max(-half);
        let mut hi = (-half + (k_max as f64 + 1.0) * h).min(half);
        let mut x1 = hi - g * (hi - lo);
        let mut x2 = lo + g * (hi - lo);
        let (mut f1, mut f2) = (speed(x1), speed(x2));
        for _ in 0..40 {
            if f1 >= f2 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - g * (hi - lo);
                f1 = speed(x1);
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + g * (hi - lo);
                f2 = speed(x2);
            }
        }
        v_max.max(f1).max(f2)
    }

    /// The passage over `duration_s` centred on closest approach, sampled every `dt_s`.
    pub fn passage(
        &self,
        storm: &Storm,
        duration_s: f64,
        dt_s: f64,
    ) -> Result<Passage, FieldError> {
        self.validate()?;
        check_storm(storm)?;
        positive("passage duration (s)", duration_s)?;
        positive("passage time step (s)", dt_s)?;
        let steps = (duration_s / dt_s).round() as usize;
        if steps < 2 {
            return Err(FieldError::Count {
                name: "passage time steps",
                count: steps,
                allowed: "at least 2 are needed: the step must be shorter than the duration",
            });
        }
        self.passage_from(storm, -0.5 * (steps - 1) as f64 * dt_s, steps, dt_s)
    }

    /// The passage of `steps` samples every `dt_s` from `start_s` (time relative to closest
    /// approach): [`Self::passage`] on any window, e.g. a storm window set by the wind.
    pub fn passage_from(
        &self,
        storm: &Storm,
        start_s: f64,
        steps: usize,
        dt_s: f64,
    ) -> Result<Passage, FieldError> {
        self.validate()?;
        check_storm(storm)?;
        positive("passage time step (s)", dt_s)?;
        if steps < 2 || !start_s.is_finite() {
            return Err(FieldError::Count {
                name: "passage time steps",
                count: steps,
                allowed: "at least 2 are needed, from a finite start time",
            });
        }
        let deck = self.deck_factor();
        let mut out = Passage {
            dt_s,
            start_s,
            speed_10m_1min_mps: Vec::with_capacity(steps),
            mean_speed_mps: Vec::with_capacity(steps),
            direction_deg: Vec::with_capacity(steps),
            normal_speed_mps: Vec::with_capacity(steps),
        };
        let mut track = self.track(storm);
        let (sin_axis, cos_axis) = self.bridge_axis_deg.to_radians().sin_cos();
        // The field at the coarse nodes c = −1 ..= ⌊(steps − 1)/stride⌋ + 2 (index c + 1), and
        // the four-point Lagrange weights of each offset between them (module doc).
        let stride = ((FIELD_STEP_S / dt_s * (1.0 + 1e-12)).floor() as usize).max(1);
        let coarse_dt = stride as f64 * dt_s;
        let nodes: Vec<(f64, f64)> = (0..(steps - 1) / stride + 4)
            .map(|c| self.wind_on_track(storm, &mut track, start_s + (c as f64 - 1.0) * coarse_dt))
            .collect();
        let weights: Vec<[f64; 4]> = (0..stride)
            .map(|o| {
                let x = o as f64 / stride as f64;
                [
                    -x * (x - 1.0) * (x - 2.0) / 6.0,
                    (x + 1.0) * (x - 1.0) * (x - 2.0) / 2.0,
                    -(x + 1.0) * x * (x - 2.0) / 2.0,
                    (x + 1.0) * x * (x - 1.0) / 6.0,
                ]
            })
            .collect();
        for p in 0..steps {
            let (c, o) = (p / stride, p % stride);
            let (vx, vy) = if o == 0 {
                nodes[c + 1]
            } else {
                let w = &weights[o];
                let n = &nodes[c..c + 4];
                (
                    w[0] * n[0].0 + w[1] * n[1].0 + w[2] * n[2].0 + w[3] * n[3].0,
                    w[0] * n[0].1 + w[1] * n[1].1 + w[2] * n[2].1 + w[3] * n[3].1,
                )
            };
            let v10 = (vx * vx + vy * vy).sqrt();
            // Blowing toward (vx, vy) means coming from the opposite azimuth.
            let from = (f64::atan2(-vx, -vy).to_degrees() + 360.0) % 360.0;
            // The upwind sector's terrain (module doc); exactly `deck` without sectors.
            let deck = match self.boundary_layer.sectors {
                None => deck,
                Some(s) => deck * terrain_speed_ratio(self.z0_m, s.z0_at(from), self.deck_height_m),
            };
            let u = deck * v10;
            out.speed_10m_1min_mps.push(v10);
            out.mean_speed_mps.push(u);
            out.direction_deg.push(from);
            // Ū |sin(θ − A)| with sin θ = −v_x/v, cos θ = −v_y/v: Ū |v_y sin A − v_x cos A|/v.
            out.normal_speed_mps
                .push(deck * (vy * sin_axis - vx * cos_axis).abs());
        }
        Ok(out)
    }
}

impl PassageModel {
    /// The storm's window set by the wind (METHOD.md §6): from the time its deck-height mean
    /// Ū first reaches `threshold_mps` until it last falls below (the eye passage included),
    /// found on a [`PEAK_SCAN_STEP_S`] clock over [`WINDOW_SEARCH_S`] and widened by one clock
    /// step on both sides (so the crossings lie inside), then padded to a whole number of
    /// [`WINDOW_QUANTUM_S`], sampled every `dt_s`. `None`: Ū stays below the threshold.
    pub fn wind_window(
        &self,
        storm: &Storm,
        threshold_mps: f64,
        dt_s: f64,
    ) -> Result<Option<Passage>, FieldError> {
        positive("window threshold (m/s)", threshold_mps)?;
        let scan = self.passage(storm, WINDOW_SEARCH_S, PEAK_SCAN_STEP_S)?;
        let above = |u: &f64| *u >= threshold_mps;
        let (Some(first), Some(last)) = (
            scan.mean_speed_mps.iter().position(above),
            scan.mean_speed_mps.iter().rposition(above),
        ) else {
            return Ok(None);
        };
        let half = 0.5 * WINDOW_SEARCH_S;
        let a = (scan.time_s(first) - PEAK_SCAN_STEP_S).max(-half);
        let b = (scan.time_s(last) + PEAK_SCAN_STEP_S).min(half);
        let length =
            (((b - a) / WINDOW_QUANTUM_S).ceil().max(1.0) * WINDOW_QUANTUM_S).min(WINDOW_SEARCH_S);
        let start = (0.5 * (a + b) - 0.5 * length).clamp(-half, half - length);
        let steps = (length / dt_s).round() as usize;
        self.passage_from(storm, start, steps, dt_s).map(Some)
    }
}

fn check_storm(storm: &Storm) -> Result<(), FieldError> {
    positive("pressure deficit (Pa)", storm.pressure_deficit_pa)?;
    positive("R_max (m)", storm.rmax_m)?;
    if !(storm.holland_b.is_finite() && (0.5..=3.0).contains(&storm.holland_b)) {
        return Err(FieldError::OutOfRange {
            name: "Holland B",
            value: storm.holland_b,
            allowed: "allowed range is 0.5 to 3.0",
        });
    }
    non_negative("translation speed (m/s)", storm.translation_speed_mps)?;
    if storm.translation_speed_mps == 0.0 {
        return Err(FieldError::OutOfRange {
            name: "translation speed (m/s)",
            value: 0.0,
            allowed: "must be > 0: a stationary storm never passes",
        });
    }
    if !storm.heading_deg.is_finite() || !storm.closest_approach_m.is_finite() {
        return Err(FieldError::OutOfRange {
            name: "heading or closest approach",
            value: f64::NAN,
            allowed: "must be finite",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(asymmetry: Asymmetry, inflow: Inflow) -> PassageModel {
        PassageModel {
            latitude_deg: 29.93,
            air_density: 1.15,
            surface_ratio: 0.9,
            ten_minute_factor: 0.93,
            z0_m: 0.003,
            deck_height_m: 50.0,
            bridge_axis_deg: 60.0,
            inflow,
            asymmetry,
            boundary_layer: BoundaryLayer::NONE,
        }
    }

    fn storm() -> Storm {
        Storm {
            pressure_deficit_pa: 5000.0,
            rmax_m: 40e3,
            holland_b: 1.4,
            translation_speed_mps: 6.0,
            heading_deg: 330.0,
            closest_approach_m: 25e3,
            track: None,
        }
    }

    /// Reference: the roughness sectors (`fields::boundary_layer`). Sectors that all carry the
    /// site's z0 give the passage without sectors bit for bit; a land sector (z0 = 0.3 m) over
    /// half the circle scales the deck-height mean and normal component of every sample whose
    /// wind comes from it by (0.3/0.003)^0.0706 ln(50/0.3)/ln(50/0.003) = 0.7285 (to 1e-12,
    /// one product) and leaves the others, the 10 m over-water wind and the direction unchanged;
    /// the passage's winds cross both sectors.
    #[test]
    fn roughness_sectors_scale_the_mean_by_the_upwind_terrain() {
        use crate::fields::boundary_layer::{IntensityModel, RoughnessSectors};
        let base = model(Asymmetry::Phadke2003, Inflow::Phadke2003);
        let plain = base.passage(&storm(), 8.0 * 3600.0, 60.0).unwrap();
        let sectors = |list: &[(f64, f64)]| PassageModel {
            boundary_layer: BoundaryLayer {
                sectors: Some(RoughnessSectors::new(list).unwrap()),
                intensity: IntensityModel::LogLaw,
            },
            ..base
        };
        let same = sectors(&[(0.0, 0.003), (180.0, 0.003)])
            .passage(&storm(), 8.0 * 3600.0, 60.0)
            .unwrap();
        assert_eq!(plain, same);
        let land = sectors(&[(0.0, 0.3), (180.0, 0.003)])
            .passage(&storm(), 8.0 * 3600.0, 60.0)
            .unwrap();
        let ratio: f64 = (100f64).powf(0.0706) * (50f64 / 0.3).ln() / (50f64 / 0.003).ln();
        assert!((ratio - 0.7285).abs() < 1e-4, "{ratio}");
        let (mut n_land, mut n_water) = (0, 0);
        for p in 0..plain.len() {
            assert_eq!(land.direction_deg[p], plain.direction_deg[p]);
            assert_eq!(land.speed_10m_1min_mps[p], plain.speed_10m_1min_mps[p]);
            let r = if plain.direction_deg[p] < 180.0 {
                n_land += 1;
                ratio
            } else {
                n_water += 1;
                1.0
            };
            assert!(
                (land.mean_speed_mps[p] - r * plain.mean_speed_mps[p]).abs()
                    < 1e-12 * plain.mean_speed_mps[p]
            );
            assert!(
                (land.normal_speed_mps[p] - r * plain.normal_speed_mps[p]).abs()
                    < 1e-12 * plain.mean_speed_mps[p]
            );
        }
        assert!(n_land > 10 && n_water > 10, "{n_land} {n_water}");
    }

    /// Reference: the Holland (1980) profile without Coriolis has its maximum √(BΔp/(ρe)) exactly at
    /// r = R_max (dV/dr = 0 there). A scan on a 0.01 % grid finds the peak radius to within the
    /// grid, and the peak value to 1e-9 relative. With Coriolis the value at R_max is
    /// √(BΔp/(ρe) + (Rf/2)²) − Rf/2 (the same equation), which `pressure_deficit_for_peak`
    /// inverts exactly (round trip to 1e-12).
    #[test]
    fn holland_peak_gradient_wind_at_rmax() {
        let (rmax, b, dp, rho) = (35e3, 1.6, 6000.0, 1.15);
        let (mut best_r, mut best_v) = (0.0, 0.0);
        for i in 1..40_000 {
            let r = rmax * (0.5 + i as f64 * 1e-4 * 0.5);
            let v = holland_gradient_wind(r, rmax, b, dp, rho, 0.0);
            if v > best_v {
                best_v = v;
                best_r = r;
            }
        }
        let vmax = (b * dp / (rho * std::f64::consts::E)).sqrt();
        assert!((best_r / rmax - 1.0).abs() < 1e-4, "{best_r}");
        assert!((best_v / vmax - 1.0).abs() < 1e-9, "{best_v} vs {vmax}");
        let f = coriolis(29.93);
        let dp2 = pressure_deficit_for_peak(55.0, rmax, b, rho, f);
        let v2 = holland_gradient_wind(rmax, rmax, b, dp2, rho, f);
        assert!((v2 - 55.0).abs() < 1e-9, "{v2}");
    }

    /// Reference: Holland (1980): without Coriolis the gradient wind at r = R_max is
    /// √(BΔp/(ρe)) exactly ((R_max/r)^B = 1 there). Evaluated at R_max for five (B, Δp) pairs
    /// spanning the engine's B range and category 1–5 deficits: equal to 4 ulp (the formula's
    /// few roundings), not a scan.
    #[test]
    fn holland_peak_equals_sqrt_b_dp_over_rho_e() {
        let rho = 1.15;
        for (b, dp) in [
            (0.8, 1500.0),
            (1.0, 3000.0),
            (1.3, 5000.0),
            (1.8, 8000.0),
            (2.2, 11000.0),
        ] {
            let v = holland_gradient_wind(30e3, 30e3, b, dp, rho, 0.0);
            let exact = (b * dp / (rho * std::f64::consts::E)).sqrt();
            assert!(
                (v - exact).abs() <= 4.0 * f64::EPSILON * exact,
                "{v} vs {exact}"
            );
        }
    }

    /// Reference: the passage sampled every 0.25 s ([`PassageModel::passage`]), whose largest
    /// 10 m speed is within its interpolation error (< 1e-5 of the peak, test below) of the
    /// true maximum. The scan-and-refine peak must agree to 2e-5 of the peak for tracks passing
    /// inside, at and outside R_max on either side, and never fall below the passage's samples
    /// by more than that.
    #[test]
    fn peak_surface_speed_matches_the_sampled_passage() {
        let m = model(Asymmetry::Phadke2003, Inflow::Phadke2003);
        for d in [-2.5, -1.0, -0.3, 0.0, 0.3, 1.0, 2.5] {
            let storm = Storm {
                closest_approach_m: d * storm().rmax_m,
                ..storm()
            };
            let p = m.passage(&storm, 8.0 * 3600.0, 0.25).unwrap();
            let sampled = p.speed_10m_1min_mps.iter().copied().fold(0.0, f64::max);
            let peak = m.peak_surface_speed(&storm, 8.0 * 3600.0);
            assert!(
                (peak - sampled).abs() < 2e-5 * sampled,
                "d = {d} R_max: {peak} vs {sampled}"
            );
        }
    }

    /// Reference: the field evaluated directly at every sample ([`PassageModel::surface_wind`]).
    /// The passage interpolates it from a 4 s clock (module doc); at 0.25 s, for storms whose
    /// track passes inside R_max and across the kinks of Phadke's inflow angle (closest approach
    /// 0.3, 1.1 and 2 R_max), the speed agrees to 1e-5 of the peak and the direction to 0.01°
    /// wherever the wind exceeds 1 m/s (measured worst 3.0e-6 and 2.6e-3°, at d = 0.3 R_max,
    /// where the direction turns fastest; a 0.01° error moves the normal component by 2e-4).
    #[test]
    fn passage_interpolation_matches_direct_field() {
        let m = model(Asymmetry::Phadke2003, Inflow::Phadke2003);
        for d in [0.3, 1.1, 2.0] {
            let storm = Storm {
                closest_approach_m: d * storm().rmax_m,
                ..storm()
            };
            let dt = 0.25;
            let p = m.passage(&storm, 8.0 * 3600.0, dt).unwrap();
            let peak = p.speed_10m_1min_mps.iter().copied().fold(0.0, f64::max);
            let (mut speed, mut angle) = (0.0_f64, 0.0_f64);
            for k in 0..p.len() {
                let (vx, vy) = m.surface_wind(&storm, p.time_s(k));
                let v = (vx * vx + vy * vy).sqrt();
                speed = speed.max((p.speed_10m_1min_mps[k] - v).abs() / peak);
                if v > 1.0 {
                    let from = (f64::atan2(-vx, -vy).to_degrees() + 360.0) % 360.0;
                    let diff = (p.direction_deg[k] - from + 540.0) % 360.0 - 180.0;
                    angle = angle.max(diff.abs());
                }
            }
            eprintln!("d = {d} R_max: speed {speed:.2e} of the peak, direction {angle:.2e}°");
            assert!(speed < 1e-5, "d = {d}: {speed}");
            assert!(angle < 1e-2, "d = {d}: {angle}");
        }
    }

    /// Reference: geometry. For a symmetric vortex (no translation term) the site's distance
    /// r(t) = √(d² + V_t²t²) is even in t, so Ū(t) is symmetric about closest approach, with any
    /// inflow angle; with the Phadke translation term and zero inflow the added component along
    /// the track is V_t·T(r)·(d/r), also even. Tolerance 1e-9 relative (round-off).
    #[test]
    fn mean_speed_symmetric_for_symmetric_track() {
        for m in [
            model(Asymmetry::None, Inflow::Phadke2003),
            model(Asymmetry::Phadke2003, Inflow::Constant { angle_deg: 0.0 }),
        ] {
            let p = m.passage(&storm(), 8.0 * 3600.0, 10.0).unwrap();
            let n = p.len();
            for i in 0..n / 2 {
                let (a, b) = (p.mean_speed_mps[i], p.mean_speed_mps[n - 1 - i]);
                assert!((a - b).abs() < 1e-9 * a.max(1.0), "{i}: {a} vs {b}");
            }
        }
        // With inflow and translation together the passage is not symmetric.
        let m = model(Asymmetry::Phadke2003, Inflow::Phadke2003);
        let p = m.passage(&storm(), 8.0 * 3600.0, 10.0).unwrap();
        let n = p.len();
        assert!((p.mean_speed_mps[n / 4] - p.mean_speed_mps[n - 1 - n / 4]).abs() > 0.01);
    }

    /// Reference: geometric duration. Without translation asymmetry, Ū ≥ U_th exactly while
    /// r_in ≤ r(t) ≤ r_out, with r_in < R_max < r_out the radii where K·V_g(r) = U_th. Since
    /// r(t)² = d² + V_t² t², the time is 2√(r_out² − d²)/V_t − 2√(r_in² − d²)/V_t (second term
    /// only if |d| < r_in). Tolerance: one sample per crossing (4 dt) from counting samples.
    #[test]
    fn duration_above_threshold_geometric_formula() {
        let m = model(Asymmetry::None, Inflow::Constant { angle_deg: 20.0 });
        let dt = 5.0;
        for (d, thr) in [(25e3, 30.0), (5e3, 40.0), (-60e3, 25.0)] {
            let mut s = storm();
            s.closest_approach_m = d;
            let p = m.passage(&s, 20.0 * 3600.0, dt).unwrap();
            let k = m.deck_factor() * m.surface_ratio;
            let f = coriolis(m.latitude_deg);
            let v = |r: f64| {
                k * holland_gradient_wind(
                    r,
                    s.rmax_m,
                    s.holland_b,
                    s.pressure_deficit_pa,
                    m.air_density,
                    f,
                )
            };
            let solve = |mut lo: f64, mut hi: f64| {
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if (v(mid) - thr) * (v(lo) - thr) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                0.5 * (lo + hi)
            };
            let r_out = solve(s.rmax_m, 2e6);
            let r_in = solve(1.0, s.rmax_m);
            let vt = s.translation_speed_mps;
            let mut expected = 2.0 * (r_out * r_out - d * d).max(0.0).sqrt() / vt;
            if d.abs() < r_in {
                expected -= 2.0 * (r_in * r_in - d * d).sqrt() / vt;
            }
            let got = p.duration_above_s(thr);
            assert!(expected > 3600.0, "a meaningful case");
            assert!(
                (got - expected).abs() <= 4.0 * dt,
                "d = {d}: {got} vs {expected}"
            );
        }
    }

    /// Reference: METHOD.md §6 thresholds: hours partition the passage, and closed hours equal
    /// the duration above the closure threshold.
    /// `passage_from` on a window of the centred passage's grid reproduces its samples
    /// exactly (the same clock and interpolation nodes when the start is a multiple of the
    /// field clock away), and `passage` is `passage_from` at −(n − 1)Δt/2.
    #[test]
    fn passage_from_is_the_centred_passage_on_its_grid() {
        let m = model(Asymmetry::Phadke2003, Inflow::Phadke2003);
        let dt = 1.0;
        let full = m.passage(&storm(), 4.0 * 3600.0, dt).unwrap();
        let again = m
            .passage_from(&storm(), full.start_s, full.len(), dt)
            .unwrap();
        assert_eq!(full, again);
        // 400 samples = 100 field-clock steps of 4 s after the start: the same field nodes,
        // their times rounded differently (1e-12 relative).
        let part = m
            .passage_from(&storm(), full.time_s(400), 1000, dt)
            .unwrap();
        for (p, (a, b)) in part
            .mean_speed_mps
            .iter()
            .zip(&full.mean_speed_mps[400..1400])
            .enumerate()
        {
            assert!((a - b).abs() <= 1e-12 * b, "sample {p}: {a} vs {b}");
            let (da, db) = (part.direction_deg[p], full.direction_deg[400 + p]);
            assert!((da - db).abs() <= 1e-9, "sample {p}: {da}° vs {db}°");
        }
    }

    /// The window set by the wind holds every sample of a fine passage with Ū ≥ the threshold
    /// and starts and ends below it; its length is a whole number of quanta; a threshold
    /// above the storm's peak gives no window, one at 1 m/s the whole searched span.
    #[test]
    fn wind_window_brackets_the_threshold_crossings() {
        let m = model(Asymmetry::Phadke2003, Inflow::Phadke2003);
        let s = storm();
        let dt = 10.0;
        let peak = m.deck_factor() * m.peak_surface_speed(&s, WINDOW_SEARCH_S);
        for threshold in [15.0, 25.0, 0.8 * peak] {
            let w = m.wind_window(&s, threshold, dt).unwrap().unwrap();
            let length = w.len() as f64 * dt;
            let quanta = length / WINDOW_QUANTUM_S;
            assert!(
                (quanta - quanta.round()).abs() < 1e-9,
                "{threshold}: {length} s"
            );
            // Every fine sample of the searched span at or above the threshold is inside.
            let fine = m.passage(&s, WINDOW_SEARCH_S, dt).unwrap();
            let above: Vec<f64> = (0..fine.len())
                .filter(|&p| fine.mean_speed_mps[p] >= threshold)
                .map(|p| fine.time_s(p))
                .collect();
            let (a, b) = (above[0], above[above.len() - 1]);
            let end = w.time_s(w.len() - 1);
            assert!(
                w.start_s <= a && end >= b,
                "{threshold}: [{a}, {b}] in [{}, {end}]",
                w.start_s
            );
            assert!(w.mean_speed_mps[0] < threshold, "{threshold}");
            assert!(w.mean_speed_mps[w.len() - 1] < threshold, "{threshold}");
            // At most one quantum plus the two widening clock steps longer than needed.
            assert!(length - (b - a) <= WINDOW_QUANTUM_S + 2.0 * PEAK_SCAN_STEP_S + 2.0 * dt);
        }
        assert!(m.wind_window(&s, 1.01 * peak, dt).unwrap().is_none());
        let all = m.wind_window(&s, 1.0, dt).unwrap().unwrap();
        assert_eq!(all.len() as f64 * dt, WINDOW_SEARCH_S);
        assert!(m.wind_window(&s, 0.0, dt).is_err());
    }

    /// Reference: cyclonic rotation. A site north of a westward-moving storm's centre (on its
    /// right) at closest approach sees, with zero inflow, wind blowing toward the west, i.e.
    /// from the east (90°); in the southern hemisphere from the west (270°).
    #[test]
    fn cyclonic_rotation_direction() {
        let mut s = storm();
        s.heading_deg = 270.0;
        s.closest_approach_m = 30e3;
        let m = model(Asymmetry::None, Inflow::Constant { angle_deg: 0.0 });
        let p = m.passage(&s, 4200.0, 600.0).unwrap();
        let mid = p.len() / 2;
        assert!((p.time_s(mid)).abs() < 1e-9);
        assert!(
            (p.direction_deg[mid] - 90.0).abs() < 1e-9,
            "{}",
            p.direction_deg[mid]
        );
        let mut south = m;
        south.latitude_deg = -20.0;
        let p = south.passage(&s, 4200.0, 600.0).unwrap();
        assert!(
            (p.direction_deg[mid] - 270.0).abs() < 1e-9,
            "{}",
            p.direction_deg[mid]
        );
    }

    /// Reference: Willoughby et al. (2006) eq. 7a at V = 50 m/s, φ = 30°:
    /// 46.4 exp(−0.775 + 0.507) = 46.4 · e^{−0.268} = 35.49 km; B (Powell et al. 2005) at
    /// R = 35.5 km, φ = 30°: 1.881 − 0.19774 − 0.3885 = 1.2948.
    #[test]
    fn willoughby_rmax_and_holland_b_values() {
        assert!((willoughby_rmax_km(50.0, 30.0) - 35.49).abs() < 0.01);
        assert!((holland_b_powell(35.5, 30.0) - 1.294_76).abs() < 1e-5);
    }

    /// Bad input: zero translation, B out of range, a time step longer than the passage.
    #[test]
    fn bad_storms_are_rejected() {
        let m = model(Asymmetry::None, Inflow::Phadke2003);
        let mut s = storm();
        s.translation_speed_mps = 0.0;
        assert!(m.passage(&s, 3600.0, 1.0).is_err());
        let mut s = storm();
        s.holland_b = 4.0;
        assert!(m.passage(&s, 3600.0, 1.0).is_err());
        assert!(m.passage(&storm(), 3600.0, 4000.0).is_err());
        assert!(m.passage(&storm(), -1.0, 1.0).is_err());
    }
}
