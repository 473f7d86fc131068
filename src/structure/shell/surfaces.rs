//! One deck-panel influence run: mesh → K → one Cholesky → the detail stresses per unit wheel
//! load over a grid of tyre-patch centres (adjoint solves, [`super::recovery`]), with the
//! stage timings and model sizes as data.

use super::ShellError;
use super::element::{Component, Face};
use super::orthotropic::{DeckModel, DeckSpec, DetailPoint, orthotropic_deck};
use super::recovery::{Patch, functional, influence_surfaces};
use super::solve::{Factor, assemble};
use std::time::{Duration, Instant};

/// A detail to read: where, which face, which component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetailRequest {
    pub at: DetailPoint,
    pub face: Face,
    pub component: Component,
}

/// Sizes and stage timings of a run (stored with the surfaces in the cache,
/// `crate::scene::local`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunReport {
    pub nodes: usize,
    pub elements: usize,
    pub free_dofs: usize,
    /// Stored entries of the Cholesky factor L.
    pub factor_entries: usize,
    pub positions: usize,
    pub mesh: Duration,
    pub assembly: Duration,
    pub factorisation: Duration,
    pub surfaces: Duration,
}

/// The influence surfaces of a panel.
#[derive(Debug, Clone)]
pub struct Surfaces {
    pub model: DeckModel,
    /// Tyre-patch centres, x fastest: position p = ix + iy · grid_x.len().
    pub grid_x_m: Vec<f64>,
    pub grid_y_m: Vec<f64>,
    /// `stress_pa_per_n[detail][position]`: stress (Pa) per newton of wheel load.
    pub stress_pa_per_n: Vec<Vec<f64>>,
    pub report: RunReport,
}

/// Mesh `spec`, factorise once, and read every detail under a patch of `patch_m` = (width
/// across, length along) at every grid position. A detail off the panel is an error naming it
/// by its index.
pub fn deck_surfaces(
    spec: &DeckSpec,
    details: &[DetailRequest],
    grid_x_m: &[f64],
    grid_y_m: &[f64],
    patch_m: (f64, f64),
) -> Result<Surfaces, ShellError> {
    deck_surfaces_with(spec, details, grid_x_m, grid_y_m, patch_m, &|| {})
}

/// The phases of [`deck_surfaces_with`] that call its `step`: mesh, assembly, factorisation,
/// surfaces.
pub const DECK_SURFACE_STEPS: u64 = 4;

/// [`deck_surfaces`], calling `step` after each of its [`DECK_SURFACE_STEPS`] phases (the
/// progress of `stormlife influence`).
pub fn deck_surfaces_with(
    spec: &DeckSpec,
    details: &[DetailRequest],
    grid_x_m: &[f64],
    grid_y_m: &[f64],
    patch_m: (f64, f64),
    step: &dyn Fn(),
) -> Result<Surfaces, ShellError> {
    let t0 = Instant::now();
    let model = orthotropic_deck(spec)?;
    let t1 = Instant::now();
    step();
    let system = assemble(&model.mesh)?;
    let t2 = Instant::now();
    step();
    let factor = Factor::new(&system)?;
    let t3 = Instant::now();
    step();
    let mut functionals = Vec::with_capacity(details.len());
    for (k, d) in details.iter().enumerate() {
        let points = model.stress_points(&d.at, d.face, d.component);
        if points.is_empty() {
            return Err(ShellError::Deck(format!("detail {k} is not on the panel")));
        }
        let w = 1.0 / points.len() as f64;
        let mut g = Vec::new();
        for p in &points {
            g.extend(
                functional(&model.mesh, &system, p)?
                    .into_iter()
                    .map(|(i, v)| (i, w * v)),
            );
        }
        functionals.push(g);
    }
    let mut patches = Vec::with_capacity(grid_x_m.len() * grid_y_m.len());
    for &y in grid_y_m {
        for &x in grid_x_m {
            patches.push(Patch {
                x_m: x,
                y_m: y,
                length_m: patch_m.1,
                width_m: patch_m.0,
            });
        }
    }
    let stress = influence_surfaces(&model.mesh, &system, &factor, &functionals, &patches);
    let t4 = Instant::now();
    step();
    let report = RunReport {
        nodes: model.mesh.nodes.len(),
        elements: model.mesh.elements.len(),
        free_dofs: system.dofs.free(),
        factor_entries: factor.factor_entries(),
        positions: patches.len(),
        mesh: t1 - t0,
        assembly: t2 - t1,
        factorisation: t3 - t2,
        surfaces: t4 - t3,
    };
    Ok(Surfaces {
        model,
        grid_x_m: grid_x_m.to_vec(),
        grid_y_m: grid_y_m.to_vec(),
        stress_pa_per_n: stress,
        report,
    })
}

impl Surfaces {
    /// The panel point (x, y) a detail stands at, as wheels see it: a deck-plate point
    /// itself; a rib-wall point at the top of its wall (where the wall meets the deck plate).
    pub fn panel_point(&self, at: &DetailPoint) -> (f64, f64) {
        match *at {
            DetailPoint::DeckPlate { x_m, y_m } => (x_m, y_m),
            DetailPoint::RibWall { rib, wall, x_m, .. } => {
                (x_m, self.model.wall_top_y(rib, wall).unwrap_or(f64::NAN))
            }
        }
    }
}
