//! The vehicle library: moving force, moving mass, sprung mass, quarter car, planar two-axle
//! vehicles (truck, car) and the 3-D 11-DOF HS20-44 tractor–semitrailer (METHOD.md §2).
//!
//! Parameters live in `data/vehicles/*.toml` (compiled in), each with its source. A vehicle
//! file is a [`VehicleSpec`]; [`VehicleSpec::build`] turns it into the matrices of
//! [`Vehicle`]. Static contact loads come from the static equilibrium of the built model on a
//! rigid flat road (not copied from the file), so a wrong geometry shows up as wrong axle
//! loads.
//!
//! Conventions: x backwards from the front axle, pitch nose-up positive (a point d behind the
//! centre of mass moves by z − d·θ), roll about +x positive (a point at +y moves by +y·φ),
//! g = 9.80665 m/s² (ISO 80000-3 standard gravity).

use super::VehicleError;
use super::model::{AeroMaps, ContactLaw, ContactPoint, Vehicle};
use serde::Deserialize;

pub use crate::G_MPS2;

/// The built-in vehicle types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Builtin {
    MovingForce,
    MovingMass,
    SprungMass,
    QuarterCar,
    TwoAxleTruck,
    Hs20,
    Car,
}

impl Builtin {
    pub const ALL: [Builtin; 7] = [
        Builtin::MovingForce,
        Builtin::MovingMass,
        Builtin::SprungMass,
        Builtin::QuarterCar,
        Builtin::TwoAxleTruck,
        Builtin::Hs20,
        Builtin::Car,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Builtin::MovingForce => "moving_force",
            Builtin::MovingMass => "moving_mass",
            Builtin::SprungMass => "sprung_mass",
            Builtin::QuarterCar => "quarter_car",
            Builtin::TwoAxleTruck => "two_axle_truck",
            Builtin::Hs20 => "hs20",
            Builtin::Car => "car",
        }
    }

    pub fn from_name(name: &str) -> Result<Self, VehicleError> {
        Self::ALL
            .into_iter()
            .find(|b| b.name() == name)
            .ok_or_else(|| VehicleError::Unknown {
                name: name.to_string(),
                known: Self::ALL.map(Builtin::name).join(", "),
            })
    }

    /// The data file's text.
    pub fn data(self) -> &'static str {
        match self {
            Builtin::MovingForce => include_str!("../../data/vehicles/moving_force.toml"),
            Builtin::MovingMass => include_str!("../../data/vehicles/moving_mass.toml"),
            Builtin::SprungMass => include_str!("../../data/vehicles/sprung_mass.toml"),
            Builtin::QuarterCar => include_str!("../../data/vehicles/quarter_car.toml"),
            Builtin::TwoAxleTruck => include_str!("../../data/vehicles/two_axle_truck.toml"),
            Builtin::Hs20 => include_str!("../../data/vehicles/hs20.toml"),
            Builtin::Car => include_str!("../../data/vehicles/car.toml"),
        }
    }

    pub fn spec(self) -> Result<VehicleSpec, VehicleError> {
        VehicleSpec::from_toml_str(self.data(), self.name())
    }

    pub fn build(self) -> Result<Vehicle, VehicleError> {
        self.spec()?.build()
    }
}

/// Wind-load data of a vehicle file (`[aero]`).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AeroSpec {
    pub area_m2: f64,
    pub height_m: f64,
    /// Name of the coefficient curve set in `aero_coefficients.toml`.
    pub curves: String,
}

/// A vehicle data file.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum VehicleSpec {
    MovingForce {
        name: String,
        source: String,
        load_n: f64,
    },
    MovingMass {
        name: String,
        source: String,
        mass_kg: f64,
    },
    SprungMass {
        name: String,
        source: String,
        mass_kg: f64,
        stiffness_n_per_m: f64,
        damping_ns_per_m: f64,
    },
    QuarterCar {
        name: String,
        source: String,
        body_mass_kg: f64,
        axle_mass_kg: f64,
        suspension_stiffness_n_per_m: f64,
        suspension_damping_ns_per_m: f64,
        tyre_stiffness_n_per_m: f64,
        tyre_damping_ns_per_m: f64,
    },
    TwoAxle {
        name: String,
        source: String,
        axle_loads_n: [f64; 2],
        axle_spacing_m: f64,
        axle_masses_kg: [f64; 2],
        pitch_inertia_kg_m2: f64,
        suspension_stiffness_n_per_m: [f64; 2],
        suspension_damping_ns_per_m: [f64; 2],
        tyre_stiffness_n_per_m: [f64; 2],
        tyre_damping_ns_per_m: [f64; 2],
        aero: Option<AeroSpec>,
    },
    TractorTrailer(Box<TractorTrailerSpec>),
}

/// The 11-DOF tractor–semitrailer (Wang & Huang 1992).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TractorTrailerSpec {
    pub name: String,
    pub source: String,
    pub axle_loads_n: [f64; 3],
    pub front_spacing_m: f64,
    /// Drive axle to trailer axle, 4.27–9.14 m for the HS20-44.
    pub rear_spacing_m: f64,
    pub fifth_wheel_ahead_of_drive_axle_m: f64,
    pub half_gauge_m: f64,
    pub tractor_mass_kg: f64,
    pub tractor_pitch_inertia_kg_m2: f64,
    pub tractor_roll_inertia_kg_m2: f64,
    pub trailer_mass_kg: f64,
    pub trailer_pitch_inertia_kg_m2: f64,
    pub trailer_roll_inertia_kg_m2: f64,
    pub axle_masses_kg: [f64; 3],
    pub suspension_stiffness_n_per_m: [f64; 3],
    pub suspension_damping_ns_per_m: [f64; 3],
    pub tyre_stiffness_n_per_m: [f64; 3],
    pub tyre_damping_ns_per_m: [f64; 3],
    pub aero: Option<AeroSpec>,
}

impl VehicleSpec {
    /// Parse a vehicle file; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, VehicleError> {
        let de = toml::Deserializer::parse(text).map_err(|e| VehicleError::Parse {
            origin: origin.to_string(),
            message: e.to_string().lines().next().unwrap_or("").to_string(),
        })?;
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            VehicleError::Parse {
                origin: origin.to_string(),
                message: format!("{path}: {}", e.into_inner()),
            }
        })
    }

    pub fn name(&self) -> &str {
        match self {
            VehicleSpec::MovingForce { name, .. }
            | VehicleSpec::MovingMass { name, .. }
            | VehicleSpec::SprungMass { name, .. }
            | VehicleSpec::QuarterCar { name, .. }
            | VehicleSpec::TwoAxle { name, .. } => name,
            VehicleSpec::TractorTrailer(s) => &s.name,
        }
    }

    /// Build the vehicle's matrices and contacts; static loads from static equilibrium.
    pub fn build(&self) -> Result<Vehicle, VehicleError> {
        let name = self.name().to_string();
        let positive = |what: &str, v: f64| -> Result<f64, VehicleError> {
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(VehicleError::Invalid {
                    vehicle: name.clone(),
                    what: what.to_string(),
                    why: format!("{v}; must be a finite value > 0"),
                })
            }
        };
        let non_negative = |what: &str, v: f64| -> Result<f64, VehicleError> {
            if v >= 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(VehicleError::Invalid {
                    vehicle: name.clone(),
                    what: what.to_string(),
                    why: format!("{v}; must be a finite value ≥ 0"),
                })
            }
        };
        let vehicle = match self {
            VehicleSpec::MovingForce { load_n, .. } => {
                let p = positive("load_n", *load_n)?;
                Vehicle {
                    name: name.clone(),
                    dof_names: vec![],
                    mass: vec![],
                    damping: vec![],
                    stiffness: vec![],
                    contacts: vec![ContactPoint {
                        x_offset_m: 0.0,
                        y_offset_m: 0.0,
                        dofs: vec![],
                        law: ContactLaw::Force,
                        static_load_n: p,
                    }],
                    gross_weight_n: p,
                    aero: None,
                }
            }
            VehicleSpec::MovingMass { mass_kg, .. } => {
                let m = positive("mass_kg", *mass_kg)?;
                Vehicle {
                    name: name.clone(),
                    dof_names: vec!["mass_bounce".into()],
                    mass: vec![m],
                    damping: vec![0.0],
                    stiffness: vec![0.0],
                    contacts: vec![ContactPoint {
                        x_offset_m: 0.0,
                        y_offset_m: 0.0,
                        dofs: vec![(0, 1.0)],
                        law: ContactLaw::Rigid,
                        static_load_n: m * G_MPS2,
                    }],
                    gross_weight_n: m * G_MPS2,
                    aero: None,
                }
            }
            VehicleSpec::SprungMass {
                mass_kg,
                stiffness_n_per_m,
                damping_ns_per_m,
                ..
            } => {
                let m = positive("mass_kg", *mass_kg)?;
                let mut b = Builder::new(&["mass_bounce"]);
                b.mass[0] = m;
                b.gravity[0] = -m * G_MPS2;
                b.contact(
                    0.0,
                    0.0,
                    vec![(0, 1.0)],
                    positive("stiffness_n_per_m", *stiffness_n_per_m)?,
                    non_negative("damping_ns_per_m", *damping_ns_per_m)?,
                );
                b.finish(&name, None)?
            }
            VehicleSpec::QuarterCar {
                body_mass_kg,
                axle_mass_kg,
                suspension_stiffness_n_per_m,
                suspension_damping_ns_per_m,
                tyre_stiffness_n_per_m,
                tyre_damping_ns_per_m,
                ..
            } => {
                let mut b = Builder::new(&["body_bounce", "axle_bounce"]);
                let (ms, mu) = (
                    positive("body_mass_kg", *body_mass_kg)?,
                    positive("axle_mass_kg", *axle_mass_kg)?,
                );
                b.mass[0] = ms;
                b.mass[3] = mu;
                b.gravity = vec![-ms * G_MPS2, -mu * G_MPS2];
                b.spring(
                    &[(0, 1.0), (1, -1.0)],
                    positive(
                        "suspension_stiffness_n_per_m",
                        *suspension_stiffness_n_per_m,
                    )?,
                    non_negative("suspension_damping_ns_per_m", *suspension_damping_ns_per_m)?,
                );
                b.contact(
                    0.0,
                    0.0,
                    vec![(1, 1.0)],
                    positive("tyre_stiffness_n_per_m", *tyre_stiffness_n_per_m)?,
                    non_negative("tyre_damping_ns_per_m", *tyre_damping_ns_per_m)?,
                );
                b.finish(&name, None)?
            }
            VehicleSpec::TwoAxle {
                axle_loads_n,
                axle_spacing_m,
                axle_masses_kg,
                pitch_inertia_kg_m2,
                suspension_stiffness_n_per_m,
                suspension_damping_ns_per_m,
                tyre_stiffness_n_per_m,
                tyre_damping_ns_per_m,
                aero,
                ..
            } => {
                let l = positive("axle_spacing_m", *axle_spacing_m)?;
                let ma = [
                    positive("axle_masses_kg[0]", axle_masses_kg[0])?,
                    positive("axle_masses_kg[1]", axle_masses_kg[1])?,
                ];
                // Suspension forces S_i = W_i − m_a,i g; body mass and centre of mass by statics.
                let s = [
                    positive(
                        "axle_loads_n[0] − axle weight",
                        axle_loads_n[0] - ma[0] * G_MPS2,
                    )?,
                    positive(
                        "axle_loads_n[1] − axle weight",
                        axle_loads_n[1] - ma[1] * G_MPS2,
                    )?,
                ];
                let mb = (s[0] + s[1]) / G_MPS2;
                let a = s[1] * l / (s[0] + s[1]); // centre of mass behind the front axle
                let d = [-a, l - a]; // axle distances behind the centre of mass
                let mut b =
                    Builder::new(&["body_bounce", "body_pitch", "axle1_bounce", "axle2_bounce"]);
                let n = 4;
                b.mass[0] = mb;
                b.mass[n + 1] = positive("pitch_inertia_kg_m2", *pitch_inertia_kg_m2)?;
                b.mass[2 * n + 2] = ma[0];
                b.mass[3 * n + 3] = ma[1];
                b.gravity = vec![-mb * G_MPS2, 0.0, -ma[0] * G_MPS2, -ma[1] * G_MPS2];
                for i in 0..2 {
                    b.spring(
                        &[(0, 1.0), (1, -d[i]), (2 + i, -1.0)],
                        positive(
                            "suspension_stiffness_n_per_m",
                            suspension_stiffness_n_per_m[i],
                        )?,
                        non_negative(
                            "suspension_damping_ns_per_m",
                            suspension_damping_ns_per_m[i],
                        )?,
                    );
                }
                for i in 0..2 {
                    b.contact(
                        if i == 0 { 0.0 } else { l },
                        0.0,
                        vec![(2 + i, 1.0)],
                        positive("tyre_stiffness_n_per_m", tyre_stiffness_n_per_m[i])?,
                        non_negative("tyre_damping_ns_per_m", tyre_damping_ns_per_m[i])?,
                    );
                }
                let maps = aero.as_ref().map(|a| {
                    // Lift on the body bounce, moments on the body pitch; roll has no DOF in a
                    // planar model, so the rolling moment is not carried (see vehicle_wind).
                    let mut lift = vec![0.0; n];
                    lift[0] = 1.0;
                    let mut pitch = vec![0.0; n];
                    pitch[1] = 1.0;
                    AeroMaps {
                        area_m2: a.area_m2,
                        height_m: a.height_m,
                        lift,
                        roll: vec![0.0; n],
                        pitch,
                        curves: a.curves.clone(),
                    }
                });
                b.finish(&name, maps)?
            }
            VehicleSpec::TractorTrailer(spec) => build_tractor_trailer(spec)?,
        };
        vehicle.validate()?;
        Ok(vehicle)
    }
}

/// Assemble M, C, K and the contacts from springs between linear combinations of DOFs, then
/// find the static contact loads on a rigid flat road.
struct Builder {
    names: Vec<String>,
    mass: Vec<f64>,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    /// Gravity as generalised forces (N, N·m).
    gravity: Vec<f64>,
    contacts: Vec<ContactPoint>,
}

impl Builder {
    fn new(names: &[&str]) -> Self {
        let n = names.len();
        Self {
            names: names.iter().map(|s| s.to_string()).collect(),
            mass: vec![0.0; n * n],
            damping: vec![0.0; n * n],
            stiffness: vec![0.0; n * n],
            gravity: vec![0.0; n],
            contacts: vec![],
        }
    }

    /// A spring k and damper c acting on the relative displacement gᵀz.
    fn spring(&mut self, g: &[(usize, f64)], k: f64, c: f64) {
        let n = self.names.len();
        for &(i, gi) in g {
            for &(j, gj) in g {
                self.stiffness[i * n + j] += k * gi * gj;
                self.damping[i * n + j] += c * gi * gj;
            }
        }
    }

    fn contact(&mut self, x: f64, y: f64, dofs: Vec<(usize, f64)>, k: f64, c: f64) {
        self.contacts.push(ContactPoint {
            x_offset_m: x,
            y_offset_m: y,
            dofs,
            law: ContactLaw::Spring {
                stiffness_n_per_m: k,
                damping_ns_per_m: c,
            },
            static_load_n: 0.0,
        });
    }

    /// Static equilibrium on a rigid flat road: (K + Σ k_c e_c e_cᵀ) z = F_g, P_c = −k_c e_cᵀz.
    fn finish(mut self, name: &str, aero: Option<AeroMaps>) -> Result<Vehicle, VehicleError> {
        let n = self.names.len();
        let mut k = nalgebra::DMatrix::from_row_slice(n, n, &self.stiffness);
        for c in &self.contacts {
            if let ContactLaw::Spring {
                stiffness_n_per_m, ..
            } = c.law
            {
                for &(i, ei) in &c.dofs {
                    for &(j, ej) in &c.dofs {
                        k[(i, j)] += stiffness_n_per_m * ei * ej;
                    }
                }
            }
        }
        let f = nalgebra::DVector::from_column_slice(&self.gravity);
        let z = k.lu().solve(&f).ok_or_else(|| VehicleError::Invalid {
            vehicle: name.to_string(),
            what: "stiffness".into(),
            why: "the vehicle on its tyres is a mechanism (singular stiffness)".into(),
        })?;
        let mut gross = 0.0;
        for c in &mut self.contacts {
            if let ContactLaw::Spring {
                stiffness_n_per_m, ..
            } = c.law
            {
                let wheel: f64 = c.dofs.iter().map(|&(i, e)| e * z[i]).sum();
                c.static_load_n = -stiffness_n_per_m * wheel;
                gross += c.static_load_n;
            }
        }
        Ok(Vehicle {
            name: name.to_string(),
            dof_names: self.names,
            mass: self.mass,
            damping: self.damping,
            stiffness: self.stiffness,
            contacts: self.contacts,
            gross_weight_n: gross,
            aero,
        })
    }
}

/// The 3-D 11-DOF tractor–semitrailer (Wang & Huang 1992; Deng & Cai 2010).
///
/// Built on 12 DOFs (tractor z₁ θ₁ φ₁, trailer z₂ θ₂ φ₂, axles z_a φ_a × 3), reduced by the
/// fifth-wheel constraint z₂ = z₁ − d₁₅θ₁ + d₂₅θ₂ (vertical displacement of both bodies equal
/// at the pin; d = distance of the pin behind each body's centre of mass) with d = T d_ind,
/// M′ = TᵀMT, C′ = TᵀCT, K′ = TᵀKT, F′ = TᵀF. Every mass, inertia, spring and damper is first
/// scaled by (Σ axle loads / g) / Σ masses so the gross weight is the sum of the axle loads;
/// the centres of mass are then placed by statics so that the static axle loads come out as
/// given (the geometry check of METHOD.md §2).
#[allow(clippy::needless_range_loop)] // axle index addresses several per-axle arrays
fn build_tractor_trailer(s: &TractorTrailerSpec) -> Result<Vehicle, VehicleError> {
    let bad = |what: &str, why: String| VehicleError::Invalid {
        vehicle: s.name.clone(),
        what: what.to_string(),
        why,
    };
    let finite_pos = |v: f64| v > 0.0 && v.is_finite();
    let all = [
        s.front_spacing_m,
        s.rear_spacing_m,
        s.half_gauge_m,
        s.tractor_mass_kg,
        s.tractor_pitch_inertia_kg_m2,
        s.tractor_roll_inertia_kg_m2,
        s.trailer_mass_kg,
        s.trailer_pitch_inertia_kg_m2,
        s.trailer_roll_inertia_kg_m2,
    ];
    if let Some(v) = all
        .iter()
        .chain(&s.axle_loads_n)
        .chain(&s.axle_masses_kg)
        .chain(&s.suspension_stiffness_n_per_m)
        .chain(&s.tyre_stiffness_n_per_m)
        .find(|v| !finite_pos(**v))
        .or_else(|| {
            s.suspension_damping_ns_per_m
                .iter()
                .chain(&s.tyre_damping_ns_per_m)
                .find(|v| !(**v >= 0.0 && v.is_finite()))
        })
    {
        return Err(bad(
            "parameters",
            format!("{v}; every mass, load, length and stiffness must be > 0"),
        ));
    }
    if s.name == "hs20" && !(4.27..=9.14).contains(&s.rear_spacing_m) {
        return Err(bad(
            "rear_spacing_m",
            format!(
                "{} m; the HS20-44 rear spacing is 4.27–9.14 m",
                s.rear_spacing_m
            ),
        ));
    }
    let x5 = s.front_spacing_m - s.fifth_wheel_ahead_of_drive_axle_m;
    if !(x5 > 0.0 && x5 < s.front_spacing_m + s.rear_spacing_m) {
        return Err(bad(
            "fifth_wheel_ahead_of_drive_axle_m",
            format!(
                "{}; the fifth wheel must lie between the front and trailer axles",
                s.fifth_wheel_ahead_of_drive_axle_m
            ),
        ));
    }
    let gross = s.axle_loads_n.iter().sum::<f64>();
    let recalled = s.tractor_mass_kg + s.trailer_mass_kg + s.axle_masses_kg.iter().sum::<f64>();
    let f = gross / G_MPS2 / recalled;
    let (m1, m2) = (s.tractor_mass_kg * f, s.trailer_mass_kg * f);
    let ma = s.axle_masses_kg.map(|m| m * f);
    let b = s.half_gauge_m;
    // Axle positions behind the front axle; suspension forces S_i = W_i − m_a,i g.
    let xa = [0.0, s.front_spacing_m, s.front_spacing_m + s.rear_spacing_m];
    let sus: [f64; 3] = std::array::from_fn(|i| s.axle_loads_n[i] - ma[i] * G_MPS2);
    if let Some(v) = sus.iter().find(|v| **v <= 0.0) {
        return Err(bad(
            "axle_loads_n",
            format!("suspension force {v} N ≤ 0: axle heavier than its load"),
        ));
    }
    // Trailer: m₂g = F₅ + S₃; moments about its centre of mass give x_c2.
    let f5 = m2 * G_MPS2 - sus[2];
    let xc2 = (f5 * x5 + sus[2] * xa[2]) / (f5 + sus[2]);
    // Tractor: moments about the front axle: S₂x₂ = m₁g x_c1 + F₅x₅.
    let xc1 = (sus[1] * xa[1] - f5 * x5) / (m1 * G_MPS2);
    if !(f5 > 0.0 && xc1 > 0.0 && xc1 < xa[1] && xc2 > x5 && xc2 < xa[2]) {
        return Err(bad(
            "geometry",
            format!(
                "the axle loads {:?} N cannot be carried: fifth-wheel load {f5:.0} N, tractor centre {xc1:.3} m, trailer centre {xc2:.3} m behind the front axle",
                s.axle_loads_n
            ),
        ));
    }
    let (d15, d25) = (x5 - xc1, x5 - xc2);
    // 12 full DOFs.
    const Z1: usize = 0;
    const T1: usize = 1;
    const P1: usize = 2;
    const Z2: usize = 3;
    const T2: usize = 4;
    const P2: usize = 5;
    let za = |i: usize| 6 + 2 * i;
    let pa = |i: usize| 7 + 2 * i;
    let nf = 12;
    let mut mf = vec![0.0; nf * nf];
    let mut kf = vec![0.0; nf * nf];
    let mut cf = vec![0.0; nf * nf];
    let mut diag = |i: usize, v: f64| mf[i * nf + i] = v;
    diag(Z1, m1);
    diag(T1, s.tractor_pitch_inertia_kg_m2 * f);
    diag(P1, s.tractor_roll_inertia_kg_m2 * f);
    diag(Z2, m2);
    diag(T2, s.trailer_pitch_inertia_kg_m2 * f);
    diag(P2, s.trailer_roll_inertia_kg_m2 * f);
    for i in 0..3 {
        diag(za(i), ma[i]);
        diag(pa(i), ma[i] * b * b);
    }
    let mut gravity = vec![0.0; nf];
    gravity[Z1] = -m1 * G_MPS2;
    gravity[Z2] = -m2 * G_MPS2;
    for i in 0..3 {
        gravity[za(i)] = -ma[i] * G_MPS2;
    }
    // Suspensions: axles 1, 2 under the tractor, axle 3 under the trailer; half per side.
    for i in 0..3 {
        let (z, t, p, d) = if i < 2 {
            (Z1, T1, P1, xa[i] - xc1)
        } else {
            (Z2, T2, P2, xa[i] - xc2)
        };
        for y in [b, -b] {
            let g = [(z, 1.0), (t, -d), (p, y), (za(i), -1.0), (pa(i), -y)];
            let (k, c) = (
                0.5 * s.suspension_stiffness_n_per_m[i] * f,
                0.5 * s.suspension_damping_ns_per_m[i] * f,
            );
            for &(r, gr) in &g {
                for &(q, gq) in &g {
                    kf[r * nf + q] += k * gr * gq;
                    cf[r * nf + q] += c * gr * gq;
                }
            }
        }
    }
    // Fifth-wheel constraint: full = T · independent (11).
    let names = [
        "tractor_bounce",
        "tractor_pitch",
        "tractor_roll",
        "trailer_pitch",
        "trailer_roll",
        "axle1_bounce",
        "axle1_roll",
        "axle2_bounce",
        "axle2_roll",
        "axle3_bounce",
        "axle3_roll",
    ];
    let n = names.len();
    let mut t = vec![0.0; nf * n];
    let full_of = [Z1, T1, P1, T2, P2, 6, 7, 8, 9, 10, 11];
    for (j, &fi) in full_of.iter().enumerate() {
        t[fi * n + j] = 1.0;
    }
    t[Z2 * n] = 1.0; // z₂ ← z₁
    t[Z2 * n + 1] = -d15; // z₂ ← −d₁₅ θ₁
    t[Z2 * n + 3] = d25; // z₂ ← +d₂₅ θ₂
    let reduce = |a: &[f64]| -> Vec<f64> {
        let mut out = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                let mut acc = 0.0;
                for r in 0..nf {
                    let tri = t[r * n + i];
                    if tri == 0.0 {
                        continue;
                    }
                    for q in 0..nf {
                        acc += tri * a[r * nf + q] * t[q * n + j];
                    }
                }
                out[i * n + j] = acc;
            }
        }
        out
    };
    let reduce_vec = |v: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|j| (0..nf).map(|r| t[r * n + j] * v[r]).sum())
            .collect()
    };
    let mut builder = Builder::new(&names);
    builder.mass = reduce(&mf);
    builder.damping = reduce(&cf);
    builder.stiffness = reduce(&kf);
    builder.gravity = reduce_vec(&gravity);
    let red = |full: usize| full_of.iter().position(|&x| x == full).unwrap_or(0);
    for i in 0..3 {
        for y in [b, -b] {
            builder.contact(
                xa[i],
                y,
                vec![(red(za(i)), 1.0), (red(pa(i)), y)],
                0.5 * s.tyre_stiffness_n_per_m[i] * f,
                0.5 * s.tyre_damping_ns_per_m[i] * f,
            );
        }
    }
    let aero = s.aero.as_ref().map(|a| {
        // Loads shared by the bodies in proportion to their masses (*assumed*: side areas
        // scale with length, as do masses); applied at each body's centre of mass.
        let share2 = m2 / (m1 + m2);
        let mut lift = vec![0.0; nf];
        lift[Z1] = 1.0 - share2;
        lift[Z2] = share2;
        let mut roll = vec![0.0; nf];
        roll[P1] = 1.0 - share2;
        roll[P2] = share2;
        let mut pitch = vec![0.0; nf];
        pitch[T1] = 1.0 - share2;
        pitch[T2] = share2;
        AeroMaps {
            area_m2: a.area_m2,
            height_m: a.height_m,
            lift: reduce_vec(&lift),
            roll: reduce_vec(&roll),
            pitch: reduce_vec(&pitch),
            curves: a.curves.clone(),
        }
    });
    builder.finish(&s.name, aero)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every built-in parses, builds and validates; its gross weight equals the sum of its
    /// static contact loads (vertical equilibrium) to round-off.
    #[test]
    fn every_builtin_builds() {
        for b in Builtin::ALL {
            let v = b.build().unwrap_or_else(|e| panic!("{}: {e}", b.name()));
            let sum: f64 = v.contacts.iter().map(|c| c.static_load_n).sum();
            assert!((sum - v.gross_weight_n).abs() < 1e-9 * sum, "{}", b.name());
        }
    }

    /// AASHTO HS20-44 geometry check (METHOD.md §2): the static axle loads of the built 11-DOF
    /// model are 35.6 / 142.3 / 142.3 kN and the spacings 4.27 m. The loads come from solving
    /// the model's own static equilibrium, so 1e-6 relative is the linear-solve round-off.
    #[test]
    fn hs20_axle_loads_aashto() {
        let v = Builtin::Hs20.build().unwrap();
        assert_eq!(v.dofs(), 11);
        assert_eq!(v.contacts.len(), 6);
        let mut axle = [0.0; 3];
        let mut x = [0.0; 3];
        for (i, c) in v.contacts.iter().enumerate() {
            axle[i / 2] += c.static_load_n;
            x[i / 2] = c.x_offset_m;
        }
        for (got, want) in axle.iter().zip([35.6e3, 142.3e3, 142.3e3]) {
            assert!((got - want).abs() < 1e-6 * want, "{got} vs {want}");
        }
        assert!((x[1] - 4.27).abs() < 1e-12 && (x[2] - 8.54).abs() < 1e-12);
        // Left and right wheels carry equal loads (symmetric truck).
        for a in 0..3 {
            let (l, r) = (
                v.contacts[2 * a].static_load_n,
                v.contacts[2 * a + 1].static_load_n,
            );
            assert!((l - r).abs() < 1e-6 * l);
        }
        // The longest rear spacing is also carried; beyond the AASHTO range is refused.
        let mut s = Builtin::Hs20.spec().unwrap();
        if let VehicleSpec::TractorTrailer(t) = &mut s {
            t.rear_spacing_m = 9.14;
        }
        let v = s.build().unwrap();
        let rear: f64 = v.contacts[4].static_load_n + v.contacts[5].static_load_n;
        assert!((rear - 142.3e3).abs() < 1e-6 * 142.3e3);
        if let VehicleSpec::TractorTrailer(t) = &mut s {
            t.rear_spacing_m = 10.0;
        }
        assert!(s.build().is_err());
    }

    /// HS20 natural frequencies on a rigid road against hand estimates of the decoupled modes
    /// (symmetric truck: roll and bounce/pitch separate). Trailer roll: only the trailer axle
    /// resists it, suspension and tyre roll stiffnesses K_u3·b², K_l3·b² in series on the
    /// trailer roll inertia → 0.462 Hz (the axle's own roll inertia m_a·b² moves it by < 0.1 %).
    /// Highest mode: trailer-axle hop, √((K_u3 + K_l3)/m_a3)/2π = 14.58 Hz with the body held
    /// (its motion at 15 Hz is negligible: body modes are below 5 Hz). Tolerance 1 %. The
    /// gross-weight factor scales M and K alike and cancels.
    #[test]
    fn hs20_frequencies_hand_estimates() {
        let f = Builtin::Hs20
            .build()
            .unwrap()
            .frequencies_on_rigid_road_hz();
        assert_eq!(f.len(), 11);
        let b2 = 1.1f64 * 1.1;
        let (ks, kt) = (1969034.0 * b2, 3507429.0 * b2);
        let roll =
            (1.0 / (1.0 / ks + 1.0 / kt) / 181216.0f64).sqrt() / (2.0 * std::f64::consts::PI);
        assert!((f[0] - roll).abs() < 0.01 * roll, "{f:?} vs {roll}");
        let hop = ((1969034.0 + 3507429.0) / 653.0f64).sqrt() / (2.0 * std::f64::consts::PI);
        let top = f.iter().copied().fold(0.0, f64::max);
        assert!(
            (top - hop).abs() < 0.01 * hop || (f[9] - hop).abs() < 0.01 * hop,
            "{f:?} vs {hop}"
        );
    }

    /// Gross-weight scaling keeps frequencies (M, C, K scaled alike) and scales static loads.
    #[test]
    fn gross_weight_scaling_keeps_frequencies() {
        let v = Builtin::TwoAxleTruck.build().unwrap();
        let w = v.scaled_to_gross_weight(1.5 * v.gross_weight_n).unwrap();
        let (a, b) = (
            v.frequencies_on_rigid_road_hz(),
            w.frequencies_on_rigid_road_hz(),
        );
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-9 * x);
        }
        assert!((w.contacts[1].static_load_n - 1.5 * v.contacts[1].static_load_n).abs() < 1e-6);
        assert!(v.scaled_to_gross_weight(-1.0).is_err());
    }

    #[test]
    fn unknown_vehicle_names_the_known_ones() {
        let e = Builtin::from_name("hs25").unwrap_err().to_string();
        assert!(e.contains("hs20") && e.contains("moving_force"), "{e}");
    }
}
