//! The resolved scene as text for `check`: what each section of the study became after resolve.

use super::Scene;
use super::road::default_road;
use crate::study::fields::StormWindow;

impl Scene {
    /// The resolved scene as text for `check`: what each section became after resolve.
    pub fn describe(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let d = &self.deck;
        let f_hz = |i: usize| d.omega_rad_s[i] / std::f64::consts::TAU;
        let _ = writeln!(
            s,
            "bridge       deck {:.1} m long, {:.1} m wide, {} deck nodes; {} modes {:.3}–{:.3} Hz (modal analysis {:.2} s)",
            self.deck.length_m(),
            d.width_m,
            d.nodes(),
            d.modes(),
            f_hz(0),
            f_hz(d.modes() - 1),
            self.modal_time.as_secs_f64()
        );
        let _ = writeln!(
            s,
            "  details    {} on the deck: {}",
            d.details(),
            d.detail_names.join(", ")
        );
        if let Some(r) = self.local_report() {
            let p = &r.panel;
            let _ = writeln!(
                s,
                "  deck panel {} shells, {} free DOFs, {} tyre positions; mesh + assembly + factorisation + surfaces {:.2} s; wheel travel per step <= {:.0} mm; wander sd {:.3} m",
                p.elements,
                p.free_dofs,
                p.positions,
                (p.mesh + p.assembly + p.factorisation + p.surfaces).as_secs_f64(),
                self.plan
                    .local
                    .as_ref()
                    .map_or(0.0, |l| l.max_travel_per_step_m)
                    * 1e3,
                self.plan.wander.sd_m()
            );
            for l in &r.details {
                let _ = writeln!(
                    s,
                    "  local      {} reads panel detail {}: peak |I| {:.4} MPa/kN, edge/peak {:.3} (ends {:.3}, sides {:.3}), {}",
                    l.name,
                    l.local,
                    l.peak_mpa_per_kn,
                    l.edge_ratio(),
                    l.edge.ends,
                    l.edge.sides,
                    if l.with_global {
                        "plus the global stress (longitudinal)"
                    } else {
                        "local only (not a longitudinal component)"
                    }
                );
                if let Some(w) = l.edge_warning() {
                    let _ = writeln!(s, "  {w}");
                }
            }
        }
        match &self.plan.aero {
            Some(a) => {
                let c = &a.section;
                let _ = writeln!(
                    s,
                    "aero         B {:.2} m, D {:.2} m, C_D {}, C_L {} (slope {}/rad), C_M {} (slope {}/rad); derivatives {}, admittance of the deck's buffeting forces {}, stable to {} m/s",
                    c.width_m,
                    c.depth_m,
                    c.drag,
                    c.lift,
                    c.lift_slope,
                    c.moment,
                    c.moment_slope,
                    a.derivatives_label,
                    a.admittance.describe(),
                    a.stability_check_mps
                );
            }
            None => {
                let _ = writeln!(s, "aero         none: no wind forces on the deck");
            }
        }
        if let Some(site) = &self.plan.site {
            let _ = writeln!(
                s,
                "site         {}: latitude {}°, deck {} m above ground, bridge axis {}°, z0 {} m",
                site.name, site.latitude_deg, site.deck_height_m, site.bridge_axis_deg, site.z0_m
            );
        }
        match &self.plan.wind {
            Some(w) => {
                let _ = writeln!(
                    s,
                    "wind         Δt {} s, cut-off {} Hz, {} deck points, everyday records {} s, {}",
                    w.dt_s,
                    w.cutoff_hz,
                    w.deck_x_m.len(),
                    w.everyday_duration_s,
                    if w.climate.is_some() {
                        "everyday climate by sector"
                    } else {
                        "no everyday climate (still air)"
                    }
                );
            }
            None => {
                let _ = writeln!(s, "wind         none: still air");
            }
        }
        match &self.plan.hurricanes {
            Some(h) => {
                let z = &h.hazard;
                let model = match &z.storms {
                    crate::sampler::hazard::StormModel::NoaaRates => format!(
                        "category shares {:?}{}",
                        z.category_shares,
                        z.decay
                            .map(|d| format!(
                                ", decay over land for {:.0} km (Kaplan & DeMaria 1995)",
                                d.landfall_distance_m / 1e3
                            ))
                            .unwrap_or_default()
                    ),
                    crate::sampler::hazard::StormModel::Hurdat2Site(m) => format!(
                        "resampled from {} HURDAT2 passages (hurdat2_site; {} pressures from the wind, {} B clamped)",
                        m.storms.len(),
                        m.pressure_from_wind,
                        m.b_clamped
                    ),
                    crate::sampler::hazard::StormModel::Hurdat2Replay {
                        site,
                        tracks,
                        seasons: (first, last),
                    } => format!(
                        "historical replay of the seasons {first}–{last} (hurdat2_replay): {} HURDAT2 passages, each once along its recorded track ({} fixes in all, interpolated in time), with its recorded parameters at closest approach ({} pressures from the wind, {} B clamped)",
                        site.storms.len(),
                        tracks.iter().map(|t| t.nodes().len()).sum::<usize>(),
                        site.pressure_from_wind,
                        site.b_clamped
                    ),
                };
                let window = match h.window {
                    StormWindow::Fixed => {
                        format!("passages {:.1} h", h.passage_duration_s / 3600.0)
                    }
                    StormWindow::Wind { threshold_mps } => format!(
                        "windows from deck-height mean {threshold_mps} m/s up and down again, wind side following the wind"
                    ),
                };
                let _ = writeln!(
                    s,
                    "hurricanes   {:.4} storms/year within {:.0} km, {model}, {window}; restricted from {} m/s, closed from {} m/s",
                    z.rate_per_year,
                    z.influence_radius_m / 1e3,
                    h.thresholds.restrict_mps,
                    h.thresholds.close_mps
                );
            }
            None => {
                let _ = writeln!(s, "hurricanes   none");
            }
        }
        let road = self.plan.road.unwrap_or_else(default_road);
        let _ = writeln!(
            s,
            "road         {}; profile step {} m{}{}{}",
            match self.road_class() {
                Some(c) => format!("class {}", c.name()),
                None => "roughness as given".to_string(),
            },
            road.dx_m,
            if self.plan.road.is_none() {
                " (no [road]: METHOD.md §1 defaults)"
            } else {
                ""
            },
            road.fault
                .map(|f| format!(", fault {} m high at x = {} m", f.height_m, f.x_m))
                .unwrap_or_default(),
            if road.deterioration.is_some() {
                ", deteriorating (Paterson 1987) with resurfacing"
            } else {
                ""
            }
        );
        if let Some(v) = &self.plan.vehicles {
            for lane in &v.lanes {
                let _ = writeln!(
                    s,
                    "  lane       {} at y = {} m, {}, {:.2} of its direction",
                    lane.name,
                    lane.y_m,
                    lane.direction.name(),
                    lane.share
                );
            }
            for c in &v.classes {
                let _ = writeln!(
                    s,
                    "  vehicle    {} ({}): share {:.3}, mean gross weight {:.1} kN, speed {} m/s{}{}",
                    c.name,
                    c.model_label,
                    c.share,
                    c.gross_weight_n.mean() / 1e3,
                    c.speed_mps.describe(),
                    if c.truck { ", truck" } else { "" },
                    if c.high_profile { ", high-profile" } else { "" }
                );
            }
            let _ = writeln!(
                s,
                "  storm      traffic ×{} before closure, ×{} after, windows of {} s",
                v.storm.evacuation_factor, v.storm.after_factor, v.storm.window_s
            );
        }
        s
    }
}
