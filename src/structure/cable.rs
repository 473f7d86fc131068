//! The cable / truss element: axial stiffness with Ernst's equivalent modulus for sag, and the
//! geometric stiffness of the initial tension.
//!
//! In local axes (x' along the chord; translations only, rotations carry nothing):
//! * axial: k_a = E_eq A / L on (u_i, u_j), [1 −1; −1 1];
//! * geometric (initial tension T): k_g = T / L on each transverse direction (v, w),
//!   [1 −1; −1 1] — the string stiffness that makes a taut cable vibrate at
//!   f_n = n/(2L)·√(T/m) (the geometric stiffness of a bar under axial force, Przemieniecki 1968);
//! * Ernst (1965, "Der E-Modul von Seilen unter Berücksichtigung des Durchhanges", Der
//!   Bauingenieur 40(2)) equivalent modulus of a sagging stay:
//!   E_eq = E / (1 + (w L_h)² E A / (12 T³)), w = weight per length (N/m), L_h = horizontal
//!   projection of the chord. Valid for taut stays (tangent modulus at the dead-load tension);
//!   without sag (or T = 0, a truss bar) E_eq = E;
//! * mass: translational only, consistent mL/6·[2 1; 1 2] or lumped mL/2, the same in every
//!   direction (so invariant under the rotation about the chord).
//!
//! The element uses the same [`super::transform::Transform`] as the frame (its y', z' may be
//! any pair normal to the chord, because the transverse stiffness and mass are isotropic), so
//! rigid end offsets work the same way (stay anchorages at the deck edge).

use super::assembly::MassMatrix;
use super::transform::Mat12;

pub use crate::G_MPS2;

/// Stiffness and mass of one cable element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableProps {
    pub length_m: f64,
    /// E_eq · A, N.
    pub ea_n: f64,
    pub tension_n: f64,
    pub mass_kg_m: f64,
}

/// Ernst's equivalent modulus (Pa) of a stay of area `area_m2`, tension `tension_n`, weight
/// per length `weight_n_m` and horizontal projected length `horizontal_m` (Ernst 1965).
pub fn ernst_modulus(
    modulus_pa: f64,
    area_m2: f64,
    tension_n: f64,
    weight_n_m: f64,
    horizontal_m: f64,
) -> f64 {
    let wl = weight_n_m * horizontal_m;
    modulus_pa / (1.0 + wl * wl * modulus_pa * area_m2 / (12.0 * tension_n.powi(3)))
}

/// Local stiffness matrix (12×12; rotations zero).
pub fn stiffness(p: &CableProps) -> Mat12 {
    let l = p.length_m;
    let mut k = Mat12::zeros();
    let axial = p.ea_n / l;
    let geometric = p.tension_n / l;
    for (dof, kk) in [(0, axial), (1, geometric), (2, geometric)] {
        k[(dof, dof)] = kk;
        k[(dof + 6, dof + 6)] = kk;
        k[(dof, dof + 6)] = -kk;
        k[(dof + 6, dof)] = -kk;
    }
    k
}

/// Local mass matrix (12×12; rotations zero).
pub fn mass(p: &CableProps, kind: MassMatrix) -> Mat12 {
    let ml = p.mass_kg_m * p.length_m;
    let mut m = Mat12::zeros();
    let (diag, off) = match kind {
        MassMatrix::Consistent => (ml / 3.0, ml / 6.0),
        MassMatrix::Lumped => (ml / 2.0, 0.0),
    };
    for dof in 0..3 {
        m[(dof, dof)] = diag;
        m[(dof + 6, dof + 6)] = diag;
        m[(dof, dof + 6)] = off;
        m[(dof + 6, dof)] = off;
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ernst's formula with the numbers of a typical long stay (E = 195 GPa, A = 0.006 m²,
    /// σ = 600 MPa, w = 0.006·7850·9.80665 N/m, L_h = 200 m): the reduction factor
    /// 1/(1 + γ²L_h²E/(12σ³)) by hand is 1/(1 + 0.0178336) = 0.982479; the stress form and
    /// the force form agree to round-off.
    #[test]
    fn ernst_stress_and_force_forms_agree() {
        let (e, a, sigma, lh): (f64, f64, f64, f64) = (195e9, 0.006, 600e6, 200.0);
        let w = a * 7850.0 * G_MPS2;
        let gamma = 7850.0 * G_MPS2;
        let stress_form = e / (1.0 + gamma * gamma * lh * lh * e / (12.0 * sigma.powi(3)));
        let force_form = ernst_modulus(e, a, sigma * a, w, lh);
        assert!((stress_form - force_form).abs() < 1e-6 * e);
        let factor = force_form / e;
        assert!((factor - 0.982479).abs() < 1e-6, "{factor}");
    }
}
