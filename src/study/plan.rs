//! The resolved study: validated, typed, SI — what the pipeline runs.

use super::lifecycle::{self as sections, Corrosion, Detail, MeasuredSpectra, OneOrMany};
use super::physics::{self, PhysicsPlan};
use super::{Ctx, RawStudy, StudyError};
use crate::sampler::resistance::ResistanceModel;
use crate::sampler::traffic::TrafficVolume;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Largest number of realisations a study may ask for.
pub const MAX_REALISATIONS: u64 = 100_000_000;
/// Longest service life (years).
pub const MAX_SERVICE_LIFE_Y: u32 = 500;

/// Default horizon of the fatigue-life extrapolation (years; issue #15).
pub const DEFAULT_LIFE_HORIZON_Y: u32 = 500;
/// Longest life horizon (years): the extrapolation is a loop over years per realisation.
pub const MAX_LIFE_HORIZON_Y: u32 = 10_000;
/// Default target reliability index: β_T = 3.5 of the AASHTO LRFD calibration (Nowak 1999,
/// NCHRP Report 368, §1.3; the target of the strength limit states, kept for the service
/// life); EN 1990:2002 Annex C Table C2 gives 1.5–3.8 for fatigue over a 50-year reference
/// period (RC2), by inspectability and damage tolerance. An assumed default: set the owner's.
pub const DEFAULT_TARGET_BETA: f64 = 3.5;
/// Range of `target_beta`: P_f from 0.5 (β = 0) to ~1e-15 (β = 8).
pub const TARGET_BETA_RANGE: (f64, f64) = (0.0, 8.0);

/// Command-line values that override the study file (validated like the file's own).
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    pub seed: Option<u64>,
    pub realisations: Option<u64>,
    /// `--set KEY=VALUE`, applied after `extends`/`remove` ([`super::set`]).
    pub sets: Vec<super::set::Assignment>,
}

/// What drives a study's damage.
#[derive(Debug, Clone)]
pub enum StudyKind {
    /// Measured stress-range spectra per truck passage (`[spectrum]`).
    Measured(MeasuredSpectra),
    /// The coupled vehicle–bridge–wind solver on the study's `[bridge]`.
    Physics(Box<PhysicsPlan>),
}

/// A resolved study.
#[derive(Debug, Clone)]
pub struct Plan {
    pub path: PathBuf,
    /// The study file as written.
    pub text: String,
    pub name: String,
    pub description: Option<String>,
    pub seed: u64,
    pub realisations: u64,
    /// Convergence stop rule: the run stops at the first block whose prefix gives
    /// COV(P_f at the horizon) ≤ this; `realisations` is then the maximum.
    pub target_pf_cov: Option<f64>,
    pub service_life_y: u32,
    /// Horizon of the fatigue-life extrapolation (≥ the service life).
    pub life_horizon_y: u32,
    /// Target reliability index: the summary and `reliability.parquet` give the first year
    /// β(t) falls below it.
    pub target_beta: f64,
    /// Years of the reliability tables and damage paths: the service life, or the life
    /// horizon when `[study] reliability_horizon = "life_horizon"` (the years past the service
    /// life then carry each realisation's loads forward, as the fatigue-life extrapolation).
    pub reliability_years: u32,
    pub details: Vec<Detail>,
    pub resistance: ResistanceModel,
    pub traffic: TrafficVolume,
    pub corrosion: Option<Corrosion>,
    pub kind: StudyKind,
    /// The data files the resolve read (measured spectra), with the digests of their bytes.
    pub data_files: Vec<super::check::DataFile>,
}

fn missing(ctx: &Ctx, section: &str, why: &str) -> StudyError {
    ctx.at(section)
        .inconsistent(format!("the section [{section}] is missing; {why}"))
}

/// A study name: it names the default output folder `results/<name>`, so it must stay one
/// folder name there. Letters, digits, `-`, `_`, `.` and spaces, not starting with `.` or a
/// space (no `..`, no hidden folder), at most [`MAX_NAME_LEN`] characters.
pub fn check_name(name: &str, ctx: &Ctx) -> Result<(), StudyError> {
    const ALLOWED: &str = "a name of letters, digits, `-`, `_`, `.` and spaces, not starting with `.` or a space (it names the folder results/<name>)";
    if name.trim().is_empty() {
        return Err(ctx.invalid("\"\"", "a non-empty name is needed"));
    }
    let shown = || format!("{name:?}");
    if name.chars().count() > MAX_NAME_LEN {
        return Err(ctx.invalid(
            shown(),
            format!("at most {MAX_NAME_LEN} characters; {ALLOWED}"),
        ));
    }
    if let Some(c) = name
        .chars()
        .find(|&c| !(c.is_alphanumeric() || matches!(c, '-' | '_' | '.' | ' ')))
    {
        return Err(ctx.invalid(shown(), format!("{c:?} is not allowed; {ALLOWED}")));
    }
    if name.starts_with('.') || name.starts_with(' ') {
        return Err(ctx.invalid(shown(), ALLOWED));
    }
    Ok(())
}

/// Longest study name (characters).
pub const MAX_NAME_LEN: usize = 100;

impl Plan {
    /// Load, parse and resolve a study file.
    pub fn load(path: &Path, overrides: Overrides) -> Result<Self, StudyError> {
        let (raw, text) = super::load_raw_with(path, &overrides.sets)?;
        Self::resolve(&raw, path, text, overrides)
    }

    pub fn resolve(
        raw: &RawStudy,
        path: &Path,
        text: String,
        overrides: Overrides,
    ) -> Result<Self, StudyError> {
        let ctx = Ctx::root(path);
        let study = ctx.at("study");
        let realisations = overrides.realisations.unwrap_or(raw.study.realisations);
        let realisations =
            study
                .at("realisations")
                .within_int(realisations, 1, MAX_REALISATIONS)?;
        let service_life_y = study.at("service_life_y").within_int(
            raw.study.service_life_y,
            1,
            MAX_SERVICE_LIFE_Y,
        )?;
        let life_horizon_y = match raw.study.life_horizon_y {
            Some(h) => {
                study
                    .at("life_horizon_y")
                    .within_int(h, service_life_y, MAX_LIFE_HORIZON_Y)?
            }
            None => DEFAULT_LIFE_HORIZON_Y.max(service_life_y),
        };
        let target_beta = match raw.study.target_beta {
            Some(b) => {
                study
                    .at("target_beta")
                    .within(b, TARGET_BETA_RANGE.0, TARGET_BETA_RANGE.1)?
            }
            None => DEFAULT_TARGET_BETA,
        };
        let reliability_years = match raw.study.reliability_horizon.as_deref() {
            None | Some("service_life") => service_life_y,
            Some("life_horizon") => life_horizon_y,
            Some(other) => {
                return Err(study.at("reliability_horizon").invalid(
                    format!("{other:?}"),
                    "one of \"service_life\" (the default) or \"life_horizon\"",
                ));
            }
        };
        let target_pf_cov = raw
            .study
            .target_pf_cov
            .map(|c| study.at("target_pf_cov").within(c, 1e-4, 1.0))
            .transpose()?;
        check_name(&raw.study.name, &study.at("name"))?;
        let physics = match (&raw.spectrum, &raw.bridge) {
            (Some(_), Some(_)) => {
                return Err(ctx.at("spectrum").inconsistent(
                    "a study is driven by measured spectra ([spectrum]) or by the bridge model ([bridge]), not both",
                ));
            }
            (None, None) => {
                return Err(missing(
                    &ctx,
                    "spectrum",
                    "give measured stress-range spectra ([spectrum]) or a bridge model ([bridge]) to drive the damage",
                ));
            }
            (None, Some(_)) => true,
            (Some(_), None) => false,
        };
        let raw_details = raw.detail.as_ref().ok_or_else(|| {
            missing(
                &ctx,
                "detail",
                "it names the fatigue details and their S-N curves",
            )
        })?;
        let details = raw_details
            .as_slice()
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let c = match raw_details {
                    OneOrMany::One(_) => ctx.at("detail"),
                    OneOrMany::Many(_) => ctx.at("detail").index(i),
                };
                sections::resolve_detail(d, &c)
            })
            .collect::<Result<Vec<_>, _>>()?;
        for (i, d) in details.iter().enumerate() {
            if details[..i].iter().any(|e| e.name == d.name) {
                return Err(ctx
                    .at("detail")
                    .index(i)
                    .at("name")
                    .invalid(format!("\"{}\"", d.name), "detail names must be unique"));
            }
        }
        let resistance = raw.resistance.as_ref().ok_or_else(|| {
            missing(
                &ctx,
                "resistance",
                "it gives the Miner sum, stress-model error and S-N scatter",
            )
        })?;
        let resistance = sections::resolve_resistance(resistance, &ctx.at("resistance"))?;
        let traffic = raw
            .traffic
            .as_ref()
            .ok_or_else(|| missing(&ctx, "traffic", "it gives the traffic volume and growth"))?;
        let traffic = sections::resolve_traffic(traffic, &ctx.at("traffic"))?;
        sections::check_traffic_at_horizon(&traffic, service_life_y, &ctx.at("traffic"))?;
        let corrosion = raw
            .corrosion
            .as_ref()
            .map(|c| sections::resolve_corrosion(c, &ctx.at("corrosion")))
            .transpose()?;
        let kind = if physics {
            if traffic.trucks_only {
                return Err(ctx.at("traffic").at("adtt_per_day").inconsistent(
                    "a study with a [bridge] simulates every vehicle class of [vehicles]: give `adt_per_day` (all vehicles)",
                ));
            }
            if raw
                .traffic
                .as_ref()
                .is_some_and(|t| t.evacuation_factor.is_some())
            {
                return Err(ctx.at("traffic").at("evacuation_factor").inconsistent(
                    "a study with a [bridge] takes its storm traffic from [vehicles.storm] (evacuation_factor, after_factor), as the crossing command does: move it there",
                ));
            }
            if corrosion.as_ref().is_some_and(|c| c.section.is_some()) {
                return Err(ctx.at("corrosion").at("section").inconsistent(
                    "with a [bridge], each [[detail]] gives its own corroded_thickness_mm and corroded_faces",
                ));
            }
            let bridge_names: Vec<&str> = raw
                .bridge
                .as_ref()
                .map(|b| b.details.iter().map(|d| d.name.as_str()).collect())
                .unwrap_or_default();
            for (i, d) in details.iter().enumerate() {
                if !bridge_names.contains(&d.name.as_str()) {
                    return Err(ctx.at("detail").index(i).at("name").invalid(
                        format!("\"{}\"", d.name),
                        format!(
                            "not a [[bridge.detail]]; the bridge has: {}",
                            bridge_names.join(", ")
                        ),
                    ));
                }
            }
            let library = raw.library.as_ref().ok_or_else(|| {
                missing(
                    &ctx,
                    "library",
                    "it sets up the everyday damage library (wind bins, samples)",
                )
            })?;
            let library = physics::resolve_library(library, &ctx.at("library"))?;
            let scene = physics::resolve_scene(
                raw,
                raw.seed(overrides.seed),
                Some(library.wind_record_s),
                &ctx,
            )?;
            StudyKind::Physics(Box::new(PhysicsPlan { library, scene }))
        } else {
            if details.len() != 1 {
                return Err(ctx.at("detail").inconsistent(
                    "a measured-spectrum study judges the one detail its spectra were measured at: give a single [detail]",
                ));
            }
            if details[0].thinning.is_some() {
                return Err(ctx.at("detail").at("corroded_thickness_mm").inconsistent(
                    "a measured-spectrum study describes the corroding member in [corrosion.section]",
                ));
            }
            if raw.library.is_some() {
                return Err(ctx
                    .at("library")
                    .inconsistent("[library] belongs to studies with a [bridge]"));
            }
            let spectra = raw
                .spectrum
                .as_ref()
                .expect("checked above: [spectrum] is present");
            let spectra = sections::resolve_spectra(spectra, &ctx.at("spectrum"))?;
            if spectra.measured_in_year > f64::from(service_life_y) {
                return Err(ctx.at("spectrum").at("measured_in_year").invalid(
                    spectra.measured_in_year,
                    format!("must lie within the service life, 0 to {service_life_y} years"),
                ));
            }
            StudyKind::Measured(spectra)
        };
        Ok(Self {
            path: path.to_path_buf(),
            text,
            name: raw.study.name.clone(),
            description: raw.study.description.clone(),
            seed: raw.seed(overrides.seed),
            realisations,
            target_pf_cov,
            service_life_y,
            life_horizon_y,
            target_beta,
            reliability_years,
            details,
            resistance,
            traffic,
            corrosion,
            kind,
            data_files: ctx.data_files()?,
        })
    }

    /// The resolved plan as text (printed by `check`, stored in the output metadata).
    pub fn describe(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "study        {} ({})", self.name, self.path.display());
        if let Some(d) = &self.description {
            let _ = writeln!(s, "             {d}");
        }
        let _ = writeln!(s, "seed         {}", self.seed);
        match self.target_pf_cov {
            Some(c) => {
                let _ = writeln!(
                    s,
                    "realisations until COV(P_f at the horizon) ≤ {c}, at most {}",
                    self.realisations
                );
            }
            None => {
                let _ = writeln!(s, "realisations {}", self.realisations);
            }
        }
        let _ = writeln!(s, "service life {} years", self.service_life_y);
        let _ = writeln!(
            s,
            "life horizon {} years (each damage path extrapolated for its fatigue life)",
            self.life_horizon_y
        );
        let _ = writeln!(s, "target β     {}", self.target_beta);
        if self.reliability_years != self.service_life_y {
            let _ = writeln!(
                s,
                "reliability  to year {} (past the service life with the loads carried forward)",
                self.reliability_years
            );
        }
        for d in &self.details {
            let thinning = d
                .thinning
                .map(|(t, f)| format!(", corrodes on {f} face(s) of {:.1} mm", t * 1e3))
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "detail       {}: S-N curve {}, below threshold: {} ({}); {} ({}){thinning}",
                d.name,
                d.curve,
                d.curve.tail().name(),
                d.curve.tail().describe(d.curve.curve.family()),
                d.kind.name(),
                if d.kind_given {
                    "given"
                } else {
                    "default from the category"
                }
            );
        }
        let r = &self.resistance;
        let _ = writeln!(
            s,
            "resistance   ln Δ ~ N({:.4}, {:.4}²), ln e ~ N({:.4}, {:.4}²), ln ε_A ~ N({:.4}, {:.4}²)",
            r.miner_sum.lambda,
            r.miner_sum.zeta,
            r.stress_error.lambda,
            r.stress_error.zeta,
            r.sn_factor.lambda,
            r.sn_factor.zeta
        );
        let t = &self.traffic;
        let (what, unit) = if t.trucks_only {
            ("ADTT₀", "trucks")
        } else {
            ("ADT₀", "vehicles")
        };
        let _ = writeln!(
            s,
            "traffic      {what} {} {unit}/day, growth {} per year ({}), lane fraction {}, {} days/year{}{}",
            t.vehicles_per_day.describe(),
            t.growth_rate_per_y.describe(),
            growth_name(t.growth),
            t.lane_fraction,
            t.days_per_year,
            t.cap_per_day
                .map(|c| format!(", capped at {c} {unit}/day"))
                .unwrap_or_default(),
            match self.kind {
                // A physics study's storm traffic is [vehicles.storm]'s.
                StudyKind::Physics(_) => String::new(),
                StudyKind::Measured(_) => format!(", evacuation ×{}", t.evacuation_factor),
            }
        );
        match &self.kind {
            StudyKind::Measured(spectra) => self.describe_spectra(spectra, &mut s),
            StudyKind::Physics(p) => {
                let l = &p.library;
                let wind = if l.wind_bin_edges_mps.is_empty() {
                    "still air (no [wind.everyday])".to_string()
                } else {
                    format!(
                        "wind bins {:?} m/s, {} wind records of {} s per bin",
                        l.wind_bin_edges_mps, l.wind_samples, l.wind_record_s
                    )
                };
                let _ = writeln!(
                    s,
                    "library      {} crossings per cell, {} speed bins per class, {wind}",
                    l.samples_per_cell, l.speed_bins,
                );
            }
        }
        self.describe_corrosion(&mut s);
        s
    }

    fn describe_spectra(&self, spectra: &MeasuredSpectra, s: &mut String) {
        let _ = writeln!(
            s,
            "spectra      measured in year {}",
            spectra.measured_in_year
        );
        for c in &spectra.classes {
            let sp = &c.spectrum;
            let _ = writeln!(
                s,
                "  {:<12} share {:.3}: {} bins, {:.3} cycles/passage, S_re(m=3) {:.2} MPa, max {:.2} MPa, D/passage {:.3e} ({})",
                c.name,
                c.share,
                sp.bins(),
                sp.total_cycles(),
                sp.equivalent_range(3.0).unwrap_or(0.0),
                sp.max_range_mpa().unwrap_or(0.0),
                sp.damage(&self.details[0].curve),
                c.source
            );
        }
    }

    /// The fatigue-strength model and what it does to each detail.
    fn describe_strength(&self, c: &super::lifecycle::Corrosion, s: &mut String) {
        use super::lifecycle::StrengthModel;
        match &c.strength {
            StrengthModel::None => {
                let _ = writeln!(
                    s,
                    "  strength   none: section loss only (fatigue_strength = \"none\")"
                );
            }
            StrengthModel::Migration(steps) => {
                let _ = writeln!(
                    s,
                    "  strength   migration: category steps on every detail (fatigue_strength = \"migration\")"
                );
                for (t, curve) in steps {
                    let _ = writeln!(s, "  migration  from {t} µm: {curve}");
                }
            }
            StrengthModel::Curve(spec) => {
                let source = match spec.exposure {
                    Some(e) => format!(
                        "{} exposure, Albrecht & Shabshab 1994: A → {}",
                        e.name(),
                        e.category().name()
                    ),
                    None => "given".to_string(),
                };
                let _ = writeln!(
                    s,
                    "  strength   curve: γ(C) = γ∞ + (1 − γ∞) exp(−C ln20 / {} µm), corroded base metal {:.1} MPa at 2e6 cycles ({source}); welded details {}",
                    spec.saturation_um,
                    spec.corroded_strength_mpa,
                    if spec.welded_reduced {
                        "reduced too"
                    } else {
                        "unchanged"
                    }
                );
                for d in &self.details {
                    let what = match c.strength_curve(d) {
                        Some(k) => format!(
                            "γ∞ = {:.4} (γ = {:.4} at {} µm)",
                            k.floor,
                            k.factor(k.saturation_um),
                            k.saturation_um
                        ),
                        None if d.kind == crate::fatigue::corrosion::DetailKind::Welded
                            && !spec.welded_reduced =>
                        {
                            "unchanged (welded: its weld governs)".to_string()
                        }
                        None => "unchanged (no stronger than corroded base metal)".to_string(),
                    };
                    let _ = writeln!(s, "  strength   {}: {what}", d.name);
                }
            }
        }
    }

    fn describe_corrosion(&self, s: &mut String) {
        match &self.corrosion {
            None => {
                let _ = writeln!(s, "corrosion    none");
            }
            Some(c) => {
                let p = &c.model.stats;
                let _ = writeln!(
                    s,
                    "corrosion    {} steel, {}: A {} µm (COV {}), B {} (COV {}), ρ {}; coating life {} years",
                    c.steel.name(),
                    c.environment.name(),
                    p.a_mean_um,
                    p.a_cov,
                    p.b_mean,
                    p.b_cov,
                    p.correlation,
                    c.model.coating_life_y.describe()
                );
                if let Some(sec) = &c.section {
                    let props = sec.properties(0.0);
                    let _ = writeln!(
                        s,
                        "  section    {} plates, {}; A {:.5} m², I {:.4e} m⁴, neutral axis {:.4} m",
                        sec.plates.len(),
                        sec.response.describe(),
                        props.area_m2,
                        props.inertia_m4,
                        props.neutral_axis_m
                    );
                }
                self.describe_strength(c, s);
            }
        }
    }
}

/// The traffic growth law as a study writes it (`[traffic] growth`).
fn growth_name(g: crate::sampler::traffic::Growth) -> &'static str {
    use crate::sampler::traffic::Growth;
    match g {
        Growth::Compound => "compound",
        Growth::Linear => "linear",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_must_stay_a_folder_name() {
        let ctx = Ctx::root(Path::new("t.toml"));
        let ctx = ctx.at("study").at("name");
        for ok in [
            "quick",
            "luling-road-poor",
            "gauge SG-4 v1.2",
            "a_b",
            "x..y",
            "Brücke",
        ] {
            check_name(ok, &ctx).unwrap();
        }
        for (bad, why) in [
            ("", "a non-empty name is needed"),
            ("  ", "a non-empty name is needed"),
            ("..", "not starting with `.`"),
            (".", "not starting with `.`"),
            (".cache", "not starting with `.`"),
            (" x", "not starting with `.` or a space"),
            ("../x", "'/' is not allowed"),
            ("a/b", "'/' is not allowed"),
            ("a\\b", "'\\\\' is not allowed"),
            ("a\0b", "'\\0' is not allowed"),
            ("a:b", "':' is not allowed"),
        ] {
            let e = check_name(bad, &ctx).unwrap_err().to_string();
            assert!(e.starts_with("t.toml: study.name = "), "{e}");
            assert!(e.contains(why), "{bad:?}: {e}");
        }
        let e = check_name(&"x".repeat(101), &ctx).unwrap_err().to_string();
        assert!(e.contains("at most 100 characters"), "{e}");
    }
}
