//! Local wheel-load stress at deck details (issue #18, METHOD.md §3a): the stress at a local
//! detail is its global modal stress plus Σ over wheels of the wheel's contact force times the
//! detail's influence surface at the wheel's position relative to the detail,
//!
//! ```text
//! σ_d(t) = S_d q(t) + Σ_c P_c(t) · I_d(x_c(t) − X_d + x̂_d, y_c(t) − Y_d + ŷ_d)
//! ```
//!
//! with (X_d, Y_d) the detail's station and transverse position on the bridge, (x̂_d, ŷ_d)
//! its position in the deck panel the surface was computed on, and I_d in MPa per newton,
//! interpolated bilinearly between the tyre-patch centres of the surface's grid and zero
//! outside it (the grid must span the region where the detail feels a wheel: the panel's
//! doc, `study::deck`, and the check in [`LocalSurface::edge_ratio`]).
//!
//! **Quasi-static local response** (*assumed*; METHOD.md §3a states the check): the local
//! modes of an orthotropic panel lie far above what a passing wheel excites. A U-rib with its
//! deck plate continuous over floor beams at L = 4 m (EI ≈ 2.1e7 N m², m ≈ 190 kg/m with the
//! surfacing) has f₁ = (π/2L²)(EI/m)^½ ≈ 32 Hz (simply supported span, the lowest mode of a
//! continuous beam of equal spans; Blevins 1979, Table 8-1), the plate between ribs several
//! hundred Hz, while a wheel at V = 25 m/s crosses one bay in L/V = 0.16 s (≈ 6 Hz): a
//! frequency ratio r ≈ 0.2 and a dynamic amplification 1/(1 − r²) ≈ 1.04 at most. The
//! dynamic part of the wheel load itself (tyre hop, body bounce) is in P_c, which the
//! coupled solver computes.

/// One local detail's influence surface on the bridge (MPa per N of wheel load).
#[derive(Debug, Clone, PartialEq)]
pub struct LocalSurface {
    /// Row of the detail in the deck's stress vector.
    pub detail: usize,
    /// Detail station along the deck and transverse position on the bridge (m).
    pub station_m: f64,
    pub y_m: f64,
    /// The detail's position in the panel (m): x̂, ŷ.
    pub panel_x_m: f64,
    pub panel_y_m: f64,
    /// Tyre-patch centres of the surface in panel coordinates, uniform, ascending.
    pub grid_x_m: Vec<f64>,
    pub grid_y_m: Vec<f64>,
    /// `mpa_per_n[ix + iy · grid_x_m.len()]`.
    pub mpa_per_n: Vec<f64>,
}

impl LocalSurface {
    /// I_d at panel coordinates (u, v): bilinear between the grid points, 0 outside the grid.
    #[inline]
    pub fn at_panel(&self, u: f64, v: f64) -> f64 {
        let (gx, gy) = (&self.grid_x_m, &self.grid_y_m);
        let (nx, ny) = (gx.len(), gy.len());
        let (Some(&x0), Some(&x1), Some(&y0), Some(&y1)) =
            (gx.first(), gx.last(), gy.first(), gy.last())
        else {
            return 0.0;
        };
        if !(u >= x0 && u <= x1 && v >= y0 && v <= y1) {
            return 0.0;
        }
        let cell = |p: f64, lo: f64, hi: f64, n: usize| -> (usize, f64) {
            if n < 2 {
                return (0, 0.0);
            }
            let s = (p - lo) / (hi - lo) * (n - 1) as f64;
            let i = (s.floor() as usize).min(n - 2);
            (i, s - i as f64)
        };
        let (i, fx) = cell(u, x0, x1, nx);
        let (j, fy) = cell(v, y0, y1, ny);
        let at = |i: usize, j: usize| self.mpa_per_n[i.min(nx - 1) + j.min(ny - 1) * nx];
        let (a, b) = (at(i, j), at(i + 1, j));
        let (c, d) = (at(i, j + 1), at(i + 1, j + 1));
        (1.0 - fy) * ((1.0 - fx) * a + fx * b) + fy * ((1.0 - fx) * c + fx * d)
    }

    /// I_d of a wheel at bridge coordinates (x, y).
    #[inline]
    pub fn at(&self, x_m: f64, y_m: f64) -> f64 {
        self.at_panel(
            x_m - self.station_m + self.panel_x_m,
            y_m - self.y_m + self.panel_y_m,
        )
    }

    /// Largest |I| on the grid's boundary over the largest |I| inside: the truncation the
    /// zero outside the grid makes (small when the grid spans the detail's reach). The larger
    /// of [`Self::edge_ratios`]' two.
    pub fn edge_ratio(&self) -> f64 {
        let e = self.edge_ratios();
        e.ends.max(e.sides)
    }

    /// The edge ratio of the grid's two kinds of edge: its first and last rows along the deck
    /// (the tyre positions nearest the panel's end floor beams, x = 0 and x = L) and its first
    /// and last columns across (nearest the panel's long edges, y = 0 and y = W).
    pub fn edge_ratios(&self) -> EdgeRatios {
        let (nx, ny) = (self.grid_x_m.len(), self.grid_y_m.len());
        let peak = self.mpa_per_n.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let (mut ends, mut sides) = (0.0_f64, 0.0_f64);
        for j in 0..ny {
            for i in 0..nx {
                let v = self.mpa_per_n[i + j * nx].abs();
                if i == 0 || i + 1 == nx {
                    ends = ends.max(v);
                }
                if j == 0 || j + 1 == ny {
                    sides = sides.max(v);
                }
            }
        }
        if peak > 0.0 {
            EdgeRatios {
                ends: ends / peak,
                sides: sides / peak,
            }
        } else {
            EdgeRatios::default()
        }
    }
}

/// [`LocalSurface::edge_ratios`]: largest |I| on an edge of the grid over the peak |I|.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EdgeRatios {
    /// On the rows nearest the panel's ends along the deck (x = 0, L: `floor_beam.bays`).
    pub ends: f64,
    /// On the columns nearest its long edges across (y = 0, W: `width_m`).
    pub sides: f64,
}

/// The local surfaces of a deck's details.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LocalStress {
    pub surfaces: Vec<LocalSurface>,
    /// Largest wheel travel per time step that samples the surfaces' peaks (m): an eighth of
    /// the dispersed tyre-patch length, which sets the width of a surface's peak along the
    /// deck (METHOD.md §3a gives the measured range error).
    pub max_travel_per_step_m: f64,
}

impl LocalStress {
    pub fn is_empty(&self) -> bool {
        self.surfaces.is_empty()
    }

    /// Add the wheel term to `stress_mpa` for a wheel at (x, y) carrying `force_n` (N,
    /// compression positive).
    #[inline]
    pub fn add_wheel(&self, x_m: f64, y_m: f64, force_n: f64, stress_mpa: &mut [f64]) {
        if force_n == 0.0 {
            return;
        }
        for s in &self.surfaces {
            let i = s.at(x_m, y_m);
            if i != 0.0 {
                stress_mpa[s.detail] += force_n * i;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane() -> LocalSurface {
        // I = 1e-6 (2 + u − 3v) on a 5 × 4 grid: bilinear interpolation is exact.
        let grid_x_m: Vec<f64> = (0..5).map(|i| 0.5 * i as f64).collect();
        let grid_y_m: Vec<f64> = (0..4).map(|j| 0.2 * j as f64).collect();
        let mut mpa_per_n = Vec::new();
        for &v in &grid_y_m {
            for &u in &grid_x_m {
                mpa_per_n.push(1e-6 * (2.0 + u - 3.0 * v));
            }
        }
        LocalSurface {
            detail: 1,
            station_m: 100.0,
            y_m: -6.0,
            panel_x_m: 1.0,
            panel_y_m: 0.3,
            grid_x_m,
            grid_y_m,
            mpa_per_n,
        }
    }

    /// A linear surface is reproduced exactly at off-grid points, the bridge-to-panel shift
    /// puts the detail's own position at (x̂, ŷ), and outside the grid the term is zero.
    #[test]
    fn bilinear_surface_and_placement() {
        let s = plane();
        let exact = |u: f64, v: f64| 1e-6 * (2.0 + u - 3.0 * v);
        for (u, v) in [
            (0.13, 0.07),
            (1.9, 0.55),
            (2.0, 0.6),
            (0.0, 0.0),
            (1.0, 0.3),
        ] {
            assert!((s.at_panel(u, v) - exact(u, v)).abs() < 1e-18, "{u} {v}");
        }
        assert!((s.at(100.0, -6.0) - exact(1.0, 0.3)).abs() < 1e-18);
        assert!((s.at(100.4, -5.9) - exact(1.4, 0.4)).abs() < 1e-18);
        assert_eq!(s.at(98.9, -6.0), 0.0);
        assert_eq!(s.at(100.0, -6.4), 0.0);
        let local = LocalStress {
            surfaces: vec![s],
            max_travel_per_step_m: 0.05,
        };
        let mut stress = [5.0, 7.0];
        local.add_wheel(100.0, -6.0, 50_000.0, &mut stress);
        assert_eq!(stress[0], 5.0);
        assert!((stress[1] - (7.0 + 50_000.0 * exact(1.0, 0.3))).abs() < 1e-12);
        // Edge ratio: |I| peaks at (2, 0) = 4e-6 (boundary) so the ratio is 1.
        assert!((local.surfaces[0].edge_ratio() - 1.0).abs() < 1e-12);
    }
}
