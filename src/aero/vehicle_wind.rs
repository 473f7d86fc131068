//! Wind forces on road vehicles (Baker 1991, "Ground vehicles in high cross winds, part I";
//! METHOD.md §2; Cai & Chen 2004, JWEIA 92, eqs. 9–11).
//!
//! Relative wind of a vehicle at speed V in a wind U blowing at angle β to the direction of
//! travel:
//!
//! ```text
//! U_R² = (V + U cos β)² + (U sin β)²,   ψ = atan(U sin β / (V + U cos β))
//! F_• = ½ρU_R² C_•(ψ) A,   M_• = ½ρU_R² C_•(ψ) A h_v
//! ```
//!
//! for the side force, lift (up), rolling moment and pitching moment (nose-up), with the
//! coefficient curves C_•(ψ) tabulated in `data/vehicles/aero_coefficients.toml` and linearly
//! interpolated in ψ (0–90°; a wind from behind, ψ > 90°, is mirrored to 180° − ψ). The side
//! force acts along the wind's lateral component.
//!
//! U is the point wind at the vehicle, quasi-steady: the deck's aerodynamic admittance
//! (`[aero] admittance`, aero/buffeting.rs) is of the deck section's buffeting forces and is not
//! applied here. The everyday records give the vehicles the unadmitted u, drawn with the same
//! phases as the admitted u the deck's forces use (`NodalWind::vehicle_u_mps`, scene/wind.rs);
//! a modal (storm) input gives them the mean only.

use super::AeroError;
use serde::Deserialize;

/// One set of coefficient curves against yaw angle.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VehicleAeroCurves {
    pub name: String,
    pub yaw_deg: Vec<f64>,
    pub side: Vec<f64>,
    pub lift: Vec<f64>,
    pub roll: Vec<f64>,
    pub pitch: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CurvesFile {
    curve: Vec<VehicleAeroCurves>,
}

/// Aerodynamic loads on one vehicle (N, N·m).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VehicleWindLoad {
    pub side_n: f64,
    pub lift_n: f64,
    pub roll_nm: f64,
    pub pitch_nm: f64,
    /// Relative speed U_R (m/s) and yaw ψ (rad).
    pub relative_speed_mps: f64,
    pub yaw_rad: f64,
}

impl VehicleAeroCurves {
    /// The built-in curve sets (`lorry`, `car`).
    pub fn builtin() -> Result<Vec<VehicleAeroCurves>, AeroError> {
        Self::parse(include_str!("../../data/vehicles/aero_coefficients.toml"))
    }

    pub fn parse(text: &str) -> Result<Vec<VehicleAeroCurves>, AeroError> {
        let f: CurvesFile = toml::from_str(text).map_err(|e| AeroError::Curves(e.to_string()))?;
        for c in &f.curve {
            c.validate()?;
        }
        Ok(f.curve)
    }

    pub fn find(sets: &[VehicleAeroCurves], name: &str) -> Result<VehicleAeroCurves, AeroError> {
        sets.iter()
            .find(|c| c.name == name)
            .cloned()
            .ok_or_else(|| {
                AeroError::Curves(format!(
                    "no curve set `{name}`; available: {}",
                    sets.iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })
    }

    fn validate(&self) -> Result<(), AeroError> {
        let n = self.yaw_deg.len();
        if n < 2
            || [&self.side, &self.lift, &self.roll, &self.pitch]
                .iter()
                .any(|v| v.len() != n)
        {
            return Err(AeroError::Curves(format!(
                "`{}`: yaw_deg has {n} values; side, lift, roll, pitch need as many (≥ 2)",
                self.name
            )));
        }
        if !self.yaw_deg.windows(2).all(|w| w[1] > w[0])
            || self.yaw_deg[0] > 0.0
            || self.yaw_deg[n - 1] < 90.0
        {
            return Err(AeroError::Curves(format!(
                "`{}`: yaw_deg must increase strictly and cover 0–90°",
                self.name
            )));
        }
        Ok(())
    }

    fn interp(&self, v: &[f64], psi_deg: f64) -> f64 {
        let x = &self.yaw_deg;
        let j = x.partition_point(|a| *a <= psi_deg).clamp(1, x.len() - 1);
        let s = ((psi_deg - x[j - 1]) / (x[j] - x[j - 1])).clamp(0.0, 1.0);
        v[j - 1] + s * (v[j] - v[j - 1])
    }

    /// Loads at vehicle speed V, wind U at angle β (rad) to the direction of travel.
    pub fn load(
        &self,
        rho_kg_m3: f64,
        area_m2: f64,
        height_m: f64,
        vehicle_speed_mps: f64,
        wind_mps: f64,
        beta_rad: f64,
    ) -> VehicleWindLoad {
        let along = vehicle_speed_mps + wind_mps * beta_rad.cos();
        let cross = wind_mps * beta_rad.sin();
        let ur2 = along * along + cross * cross;
        let psi = cross.abs().atan2(along);
        let mut psi_deg = psi.to_degrees();
        if psi_deg > 90.0 {
            psi_deg = 180.0 - psi_deg;
        }
        let q = 0.5 * rho_kg_m3 * ur2 * area_m2;
        let sign = if cross < 0.0 { -1.0 } else { 1.0 };
        VehicleWindLoad {
            side_n: sign * q * self.interp(&self.side, psi_deg),
            lift_n: q * self.interp(&self.lift, psi_deg),
            roll_nm: sign * q * height_m * self.interp(&self.roll, psi_deg),
            pitch_nm: q * height_m * self.interp(&self.pitch, psi_deg),
            relative_speed_mps: ur2.sqrt(),
            yaw_rad: psi,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Baker's relative wind: V = 25 m/s, U = 20 m/s at β = 90° → U_R = √(25² + 20²) =
    /// 32.016 m/s, ψ = atan(20/25) = 38.66°; the side force is ½ρU_R²C_S(ψ)A with C_S
    /// interpolated between the 30° and 40° entries of the lorry curve.
    #[test]
    fn baker_relative_wind_and_side_force() {
        let sets = VehicleAeroCurves::builtin().unwrap();
        let lorry = VehicleAeroCurves::find(&sets, "lorry").unwrap();
        let l = lorry.load(1.225, 10.0, 2.0, 25.0, 20.0, std::f64::consts::FRAC_PI_2);
        assert!((l.relative_speed_mps - 1025f64.sqrt()).abs() < 1e-9);
        let psi = (20.0f64 / 25.0).atan().to_degrees();
        assert!((l.yaw_rad.to_degrees() - psi).abs() < 1e-9);
        let cs = 0.90 + (psi - 30.0) / 10.0 * (1.06 - 0.90);
        assert!((l.side_n - 0.5 * 1.225 * 1025.0 * cs * 10.0).abs() < 1e-6);
        assert!(VehicleAeroCurves::find(&sets, "bus").is_err());
    }
}
