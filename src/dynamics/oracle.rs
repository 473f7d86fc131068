//! Closed-form and independent reference solutions: the oracles of the dynamics tests, and
//! the synthetic decks of the benches. Nothing here is used by the engine itself.
//!
//! * [`simply_supported_deck`]: the exact modes of a simply supported Euler–Bernoulli beam
//!   written as a [`ModalDeck`] (φ_j = √(2/(m̄L)) sin(jπx/L), ω_j = (jπ/L)²√(EI/m̄); Clough &
//!   Penzien 1993, ch. 18), with a midspan bending-stress detail.
//! * [`fryba_moving_force`]: Frýba's series for a constant force crossing that beam
//!   (Frýba 1999, "Vibration of solids and structures under moving loads", ch. 1, the undamped series, and its
//!   free-vibration continuation), undamped.
//! * [`sprung_mass_rk4`]: an independent solution of a sprung mass (or quarter car body-less
//!   spring) crossing the beam: the same equations in first-order form with the analytic sine
//!   modes, classical RK4 (not Newmark, not the Hermite deck, not the condensation).
//! * [`quarter_car_free_flight`]: the airborne phase of an undamped quarter car in closed form.
//! * [`theodorsen_flutter`]: the classical typical-section flutter speed with Theodorsen's
//!   unsteady aerodynamics, by the k-method (Theodorsen 1935; Bisplinghoff, Ashley & Halfman
//!   1955, ch. 9; Smilg & Wasserman 1942).
//! * [`sdof_variance`]: ∫|H(ω)|²S(ω)dω of a single mode.
//! * [`gaussian_process`]: a stationary Gaussian sample by the spectral representation with
//!   FFT (Shinozuka & Deodatis 1991).
//! * [`synthetic_cable_stayed_deck`]: a 40-mode, 678 m deck with 0.2–3 Hz modes (benches).

use crate::structure::ModalDeck;
use nalgebra::Complex;
use std::f64::consts::PI;

/// A simply supported beam of span L, bending stiffness EI (N·m²) and mass m̄ (kg/m) as a
/// modal deck with `modes` vertical modes sampled at `nodes` stations (exact slopes), one
/// torsion-free, lateral-free section of width B. One detail, `midspan_bottom`: the bending
/// stress at the bottom fibre at midspan with elastic section modulus 1 m³ (σ = M/W in MPa,
/// M = EI w″ with z up, so sagging puts the bottom fibre in tension, positive), i.e. the
/// stress mode EI φ_j″(L/2)·1e-6.
pub fn simply_supported_deck(
    span_m: f64,
    ei_nm2: f64,
    mass_kg_per_m: f64,
    modes: usize,
    nodes: usize,
    width_m: f64,
) -> ModalDeck {
    let a = (2.0 / (mass_kg_per_m * span_m)).sqrt();
    let x_m: Vec<f64> = (0..nodes)
        .map(|k| span_m * k as f64 / (nodes - 1) as f64)
        .collect();
    let mut w = vec![0.0; nodes * modes];
    let mut dw = vec![0.0; nodes * modes];
    for (k, x) in x_m.iter().enumerate() {
        for j in 0..modes {
            let kj = (j + 1) as f64 * PI / span_m;
            w[k * modes + j] = a * (kj * x).sin();
            dw[k * modes + j] = a * kj * (kj * x).cos();
        }
    }
    let omega: Vec<f64> = (1..=modes)
        .map(|j| (j as f64 * PI / span_m).powi(2) * (ei_nm2 / mass_kg_per_m).sqrt())
        .collect();
    // M = EI w″, φ″ = −k² a sin(kx): M_j = −EI k² a sin(kL/2) per unit q.
    let stress: Vec<f64> = (1..=modes)
        .map(|j| {
            let kj = j as f64 * PI / span_m;
            -ei_nm2 * kj * kj * a * (kj * span_m / 2.0).sin() * 1e-6
        })
        .collect();
    ModalDeck {
        omega_rad_s: omega,
        damping_ratio: vec![0.0; modes],
        x_m,
        width_m,
        w,
        dw_dx: dw,
        v: vec![0.0; nodes * modes],
        dv_dx: vec![0.0; nodes * modes],
        theta: vec![0.0; nodes * modes],
        detail_names: vec!["midspan_bottom".into()],
        stress_mpa: stress,
    }
}

/// Midspan deflection (m, up) of the simply supported beam under a constant downward force P
/// entering at x = 0 at t = 0 with speed V, by the first `terms` modes of Frýba's series,
/// undamped:
///
/// q_j(t) = −P a_j/(ω_j² − Ω_j²)·[sin Ω_j t − (Ω_j/ω_j) sin ω_j t], Ω_j = jπV/L, 0 ≤ t ≤ L/V,
/// then free vibration from the state at L/V. Requires Ω_j ≠ ω_j.
pub fn fryba_moving_force(
    span_m: f64,
    ei_nm2: f64,
    mass_kg_per_m: f64,
    force_n: f64,
    speed_mps: f64,
    terms: usize,
    t_s: f64,
) -> f64 {
    let a = (2.0 / (mass_kg_per_m * span_m)).sqrt();
    let t_off = span_m / speed_mps;
    let mut w = 0.0;
    for j in 1..=terms {
        let kj = j as f64 * PI / span_m;
        let om = kj * kj * (ei_nm2 / mass_kg_per_m).sqrt();
        let big = kj * speed_mps;
        let amp = -force_n * a / (om * om - big * big);
        let q = |t: f64| amp * ((big * t).sin() - big / om * (om * t).sin());
        let qd = |t: f64| amp * big * ((big * t).cos() - (om * t).cos());
        let qj = if t_s <= t_off {
            q(t_s)
        } else {
            let (q0, v0) = (q(t_off), qd(t_off));
            let tau = t_s - t_off;
            q0 * (om * tau).cos() + v0 / om * (om * tau).sin()
        };
        w += a * (kj * span_m / 2.0).sin() * qj;
    }
    w
}

/// The static influence line of the midspan bottom-fibre stress of [`simply_supported_deck`]
/// (MPa per N of downward load at x), by the same `modes` modes, Σ_j S_j φ_j(x)/ω_j² =
/// (2/L) Σ_j sin(k_j L/2) sin(k_j x)/k_j² ·1e-6 (the sine series of the exact influence line
/// x(L − L/2)/L of the midspan moment, truncated), and the exact line itself.
pub fn midspan_stress_influence(span_m: f64, modes: usize, x_m: f64) -> (f64, f64) {
    if !(0.0..=span_m).contains(&x_m) {
        return (0.0, 0.0);
    }
    let series: f64 = (1..=modes)
        .map(|j| {
            let k = j as f64 * PI / span_m;
            2.0 / span_m * (k * span_m / 2.0).sin() * (k * x_m).sin() / (k * k)
        })
        .sum();
    let exact = if x_m <= span_m / 2.0 {
        x_m / 2.0
    } else {
        (span_m - x_m) / 2.0
    };
    (series * 1e-6, exact * 1e-6)
}

/// Frýba's dynamic amplification: max_t |w(L/2, t)| over the crossing and `free_periods`
/// fundamental periods after it, divided by the static midspan deflection P L³/(48 EI). The
/// maximum is located on a grid of 4000 points per crossing and refined by golden-section
/// search to 1e-12 relative in t.
pub fn fryba_amplification(speed_parameter: f64, terms: usize, free_periods: f64) -> f64 {
    // Any beam: the amplification depends on α = Ω₁/ω₁ only (Frýba 1999, §1.3).
    let (l, ei, m, p): (f64, f64, f64, f64) = (30.0, 1e10, 5000.0, 1e5);
    let w1 = (PI / l).powi(2) * (ei / m).sqrt();
    let v = speed_parameter * w1 * l / PI;
    let t_end = l / v + free_periods * 2.0 * PI / w1;
    let f = |t: f64| fryba_moving_force(l, ei, m, p, v, terms, t).abs();
    let n = (4000.0 * t_end / (l / v)).ceil() as usize;
    let (mut best_t, mut best) = (0.0, 0.0);
    for k in 0..=n {
        let t = t_end * k as f64 / n as f64;
        let y = f(t);
        if y > best {
            best = y;
            best_t = t;
        }
    }
    let h = t_end / n as f64;
    let (mut lo, mut hi) = ((best_t - h).max(0.0), (best_t + h).min(t_end));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    while hi - lo > 1e-12 * t_end {
        let (c, d) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(c) > f(d) {
            hi = d;
        } else {
            lo = c;
        }
    }
    f(0.5 * (lo + hi)).max(best) / (p * l.powi(3) / (48.0 * ei))
}

/// Settings of the independent sprung-mass solution.
#[derive(Debug, Clone, Copy)]
pub struct SprungMassCase {
    pub span_m: f64,
    pub ei_nm2: f64,
    pub mass_kg_per_m: f64,
    pub damping_ratio: f64,
    pub vehicle_mass_kg: f64,
    pub stiffness_n_per_m: f64,
    pub damping_ns_per_m: f64,
    pub speed_mps: f64,
    pub modes: usize,
}

/// A sprung mass (mass on a spring k and damper c whose foot rides the beam, starting at
/// x = 0 at t = 0 in static equilibrium) crossing the simply supported beam: returns samples
/// (t, midspan deflection, mass displacement, contact force) every `every` steps of classical
/// RK4 with step `dt_s`, until the mass leaves the beam. Independent of the engine: analytic
/// modes, first-order form, explicit RK4 (Kutta 1901).
pub fn sprung_mass_rk4(case: &SprungMassCase, dt_s: f64, every: usize) -> Vec<[f64; 4]> {
    let n = case.modes;
    let l = case.span_m;
    let a = (2.0 / (case.mass_kg_per_m * l)).sqrt();
    let om: Vec<f64> = (1..=n)
        .map(|j| (j as f64 * PI / l).powi(2) * (case.ei_nm2 / case.mass_kg_per_m).sqrt())
        .collect();
    let g = 9.80665;
    let ps = case.vehicle_mass_kg * g;
    let v = case.speed_mps;
    // state: q (n), qd (n), z, zd
    let force = |t: f64, s: &[f64]| -> f64 {
        let x = v * t;
        let (mut wc, mut wcd) = (0.0, 0.0);
        for j in 0..n {
            let kj = (j + 1) as f64 * PI / l;
            wc += a * (kj * x).sin() * s[j];
            wcd += a * ((kj * x).sin() * s[n + j] + v * kj * (kj * x).cos() * s[j]);
        }
        ps + case.stiffness_n_per_m * (wc - s[2 * n]) + case.damping_ns_per_m * (wcd - s[2 * n + 1])
    };
    let deriv = |t: f64, s: &[f64], out: &mut [f64]| {
        let p = force(t, s);
        let x = v * t;
        for j in 0..n {
            let kj = (j + 1) as f64 * PI / l;
            out[j] = s[n + j];
            out[n + j] = -2.0 * case.damping_ratio * om[j] * s[n + j]
                - om[j] * om[j] * s[j]
                - a * (kj * x).sin() * p;
        }
        out[2 * n] = s[2 * n + 1];
        out[2 * n + 1] = (p - ps) / case.vehicle_mass_kg;
    };
    let dim = 2 * n + 2;
    let mut s = vec![0.0; dim];
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
    );
    let steps = (l / v / dt_s).floor() as usize;
    let mid = |s: &[f64]| {
        (0..n)
            .map(|j| a * ((j + 1) as f64 * PI / 2.0).sin() * s[j])
            .sum::<f64>()
    };
    let mut out = vec![[0.0, 0.0, 0.0, ps]];
    for k in 0..steps {
        let t = k as f64 * dt_s;
        deriv(t, &s, &mut k1);
        for i in 0..dim {
            tmp[i] = s[i] + 0.5 * dt_s * k1[i];
        }
        deriv(t + 0.5 * dt_s, &tmp, &mut k2);
        for i in 0..dim {
            tmp[i] = s[i] + 0.5 * dt_s * k2[i];
        }
        deriv(t + 0.5 * dt_s, &tmp, &mut k3);
        for i in 0..dim {
            tmp[i] = s[i] + dt_s * k3[i];
        }
        deriv(t + dt_s, &tmp, &mut k4);
        for i in 0..dim {
            s[i] += dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if (k + 1) % every == 0 {
            let t1 = t + dt_s;
            out.push([t1, mid(&s), s[2 * n], force(t1, &s)]);
        }
    }
    out
}

/// The airborne phase of an undamped quarter car that leaves the road at t = 0 from rest in
/// static equilibrium (body m_b on suspension k_s over axle m_a; tyre force gone): returns
/// (body, axle) displacements from the equilibrium position at time t after take-off.
/// Centre of mass in free fall, z_G = −g t²/2; suspension extension δ = z_b − z_a oscillates
/// about its unloaded length, δ = δ*(1 − cos ω_r t), δ* = m_b g/k_s, ω_r² = k_s(1/m_b + 1/m_a).
pub fn quarter_car_free_flight(body_kg: f64, axle_kg: f64, k_s: f64, t_s: f64) -> (f64, f64) {
    let g = 9.80665;
    let zg = -0.5 * g * t_s * t_s;
    let wr = (k_s * (1.0 / body_kg + 1.0 / axle_kg)).sqrt();
    let d = body_kg * g / k_s * (1.0 - (wr * t_s).cos());
    let mt = body_kg + axle_kg;
    (zg + axle_kg / mt * d, zg - body_kg / mt * d)
}

/// A typical section (Theodorsen 1935): semichord b, mass m and polar inertia I_α about the
/// elastic axis per unit span, static imbalance S_α = m x_α b, elastic axis a·b aft of
/// mid-chord, heave and pitch spring frequencies.
#[derive(Debug, Clone, Copy)]
pub struct TypicalSection {
    pub semichord_m: f64,
    pub mass_kg_per_m: f64,
    pub inertia_kg_m: f64,
    pub x_alpha: f64,
    pub a: f64,
    pub omega_h_rad_s: f64,
    pub omega_alpha_rad_s: f64,
    pub rho_kg_m3: f64,
}

/// The classical flutter speed and frequency (U_F, ω_F) of a typical section by the k-method:
/// for harmonic motion h = h̄e^{iωt} (h down), α = ᾱe^{iωt} (nose up), Theodorsen's forces
///
/// L = πρb²(ḧ + Uα̇ − baα̈) + 2πρUbC(k)[ḣ + Uα + b(½ − a)α̇]
/// M = πρb²[baḧ − Ub(½ − a)α̇ − b²(⅛ + a²)α̈] + 2πρUb²(a + ½)C(k)[ḣ + Uα + b(½ − a)α̇]
///
/// are ω² times a complex matrix of k = bω/U alone, so the equations m ḧ + S α̈ + K_h h = −L,
/// S ḧ + I α̈ + K_α α = M become K x = ω² Z(k) x. The eigenvalues λ = 1/ω² of K⁻¹Z(k) are
/// real at flutter (k-method artificial damping g = Im λ/Re λ = 0); scanning k downwards from
/// 5 finds the first sign change of Im λ, refined by bisection to 1e-12.
pub fn theodorsen_flutter(s: &TypicalSection) -> Option<(f64, f64)> {
    let (b, rho) = (s.semichord_m, s.rho_kg_m3);
    let m = s.mass_kg_per_m;
    let sa = m * s.x_alpha * b;
    let kh = m * s.omega_h_rad_s.powi(2);
    let ka = s.inertia_kg_m * s.omega_alpha_rad_s.powi(2);
    let i = Complex::new(0.0, 1.0);
    let one = Complex::new(1.0, 0.0);
    // Returns the two eigenvalues λ of K⁻¹Z(k), sorted by real part.
    let eig = |k: f64| -> [Complex<f64>; 2] {
        let (f, g) = crate::aero::flutter_derivatives::theodorsen(k);
        let c = Complex::new(f, g);
        let a = s.a;
        // L/ω² and M/ω² as rows on (h, α): U/ω = b/k.
        let circ_h = 2.0 * PI * rho * b * c * (i * b / k);
        let circ_a = 2.0 * PI * rho * b * c * (b * b / (k * k) * one + i * b * b / k * (0.5 - a));
        let l_h = PI * rho * b * b * (-one) + circ_h;
        let l_a = PI * rho * b * b * (i * b / k + b * a * one) + circ_a;
        let m_h = PI * rho * b * b * (-b * a * one) + b * (a + 0.5) * circ_h;
        let m_a = PI * rho * b * b * (-(i * b / k) * b * (0.5 - a) + b * b * (0.125 + a * a) * one)
            + b * (a + 0.5) * circ_a;
        // K x = ω²(M_s x − [L; −M]) ... rows: K_h h = ω²(m h + S α − L̂x); K_α α = ω²(S h + I α + M̂x)
        let z = [
            [m * one - l_h, sa * one - l_a],
            [sa * one + m_h, s.inertia_kg_m * one + m_a],
        ];
        let a11 = z[0][0] / kh;
        let a12 = z[0][1] / kh;
        let a21 = z[1][0] / ka;
        let a22 = z[1][1] / ka;
        let tr = a11 + a22;
        let det = a11 * a22 - a12 * a21;
        let disc = (tr * tr - 4.0 * det).sqrt();
        let mut l = [(tr + disc) * 0.5, (tr - disc) * 0.5];
        l.sort_by(|x, y| x.re.total_cmp(&y.re));
        l
    };
    // Track the branch with the larger real part (lower frequency)… scan both branches.
    let mut best: Option<(f64, f64)> = None;
    for branch in 0..2 {
        let g = |k: f64| {
            let l = eig(k)[branch];
            l.im / l.re
        };
        let mut k_hi = 5.0;
        let mut g_hi = g(k_hi);
        let n = 5000;
        for step in 1..=n {
            let k = 5.0 * (1.0 - step as f64 / n as f64).max(1e-4);
            let gk = g(k);
            if gk.signum() != g_hi.signum() {
                let (mut lo, mut hi) = (k, k_hi);
                let s_lo = gk.signum();
                while hi - lo > 1e-12 {
                    let mid = 0.5 * (lo + hi);
                    if g(mid).signum() == s_lo {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let kf = 0.5 * (lo + hi);
                let l = eig(kf)[branch];
                if l.re > 0.0 {
                    let w = 1.0 / l.re.sqrt();
                    let u = b * w / kf;
                    if best.is_none_or(|(bu, _)| u < bu) {
                        best = Some((u, w));
                    }
                }
                break;
            }
            k_hi = k;
            g_hi = gk;
        }
    }
    best
}

/// Variance of q for q̈ + 2ζωq̇ + ω²q = Q with one-sided force PSD S(ω) (per rad/s):
/// σ² = ∫₀^∞ S(ω)/[(ω_n² − ω²)² + (2ζω_nω)²] dω, composite Simpson on [ω_lo, ω_hi] with `n`
/// (even) panels, graded near resonance by the substitution ω = ω_n + ζω_n tan θ.
pub fn sdof_variance(
    omega_n: f64,
    zeta: f64,
    psd_per_rad_s: impl Fn(f64) -> f64,
    omega_lo: f64,
    omega_hi: f64,
    n: usize,
) -> f64 {
    let h2 =
        |w: f64| 1.0 / ((omega_n * omega_n - w * w).powi(2) + (2.0 * zeta * omega_n * w).powi(2));
    let bw = zeta * omega_n;
    let th = |w: f64| ((w - omega_n) / bw).atan();
    let (a, b) = (th(omega_lo), th(omega_hi));
    let n = n + n % 2;
    let hstep = (b - a) / n as f64;
    let f = |t: f64| {
        let w = omega_n + bw * t.tan();
        let jac = bw / t.cos().powi(2);
        psd_per_rad_s(w) * h2(w) * jac
    };
    let mut s = f(a) + f(b);
    for k in 1..n {
        let t = a + k as f64 * hstep;
        s += if k % 2 == 1 { 4.0 } else { 2.0 } * f(t);
    }
    s * hstep / 3.0
}

/// A zero-mean stationary Gaussian sample of `n_steps` values at step Δt with one-sided PSD
/// S(f) per Hz, by the spectral representation x(t) = Σ_k √(2S(f_k)Δf) cos(2πf_k t + θ_k)
/// (Shinozuka & Deodatis 1991, eq. 45), θ_k ~ U(0, 2π), f_k = kΔf for k = 1..N_f with
/// Δf = 1/(N Δt), N = the FFT length (≥ n_steps, a power of two); evaluated with one FFT.
/// Its period N·Δt exceeds the record, so the sample is not periodic within it.
pub fn gaussian_process(
    psd_per_hz: impl Fn(f64) -> f64,
    dt_s: f64,
    n_steps: usize,
    rng: &mut impl rand::Rng,
) -> Vec<f64> {
    use rand::RngExt;
    use rustfft::{FftPlanner, num_complex::Complex as C};
    let n = (2 * n_steps).next_power_of_two();
    let df = 1.0 / (n as f64 * dt_s);
    let mut buf = vec![C::new(0.0, 0.0); n];
    for (k, slot) in buf.iter_mut().enumerate().take(n / 2).skip(1) {
        let f = k as f64 * df;
        let amp = (2.0 * psd_per_hz(f) * df).sqrt();
        let th = rng.random::<f64>() * 2.0 * PI;
        *slot = C::new(amp * th.cos(), amp * th.sin());
    }
    let fft = FftPlanner::new().plan_fft_inverse(n);
    fft.process(&mut buf);
    buf.iter().take(n_steps).map(|c| c.re).collect()
}

/// Quasi-steady section coefficients of the [`synthetic_cable_stayed_deck`] (B = 23 m,
/// D = 4 m; *illustrative* values of a streamlined box: C_D 1.0, C_L −0.1, C_M 0.02, slopes
/// C_L′ 3.5 and C_M′ 1.1 per rad), shared by the tests and benches that put it in wind.
pub fn synthetic_deck_section() -> crate::aero::SectionCoefficients {
    crate::aero::SectionCoefficients {
        width_m: 23.0,
        depth_m: 4.0,
        drag: 1.0,
        lift: -0.1,
        moment: 0.02,
        drag_slope: 0.0,
        lift_slope: 3.5,
        moment_slope: 1.1,
    }
}

/// A synthetic deck like the default cable-stayed bridge for the benches: 678 m long, 23 m
/// wide, `modes` modes with frequencies spaced geometrically from 0.2 to 3 Hz, alternating
/// vertical, torsional and lateral sine shapes of increasing order on 121 nodes, 0.5 %
/// damping, three stress details at 1/4, 1/2 and 3/4 span (1 MPa per 0.01 m of modal
/// vertical displacement there, *illustrative*).
pub fn synthetic_cable_stayed_deck(modes: usize) -> ModalDeck {
    let (l, nodes) = (678.0, 121);
    let x_m: Vec<f64> = (0..nodes)
        .map(|k| l * k as f64 / (nodes - 1) as f64)
        .collect();
    let mut deck = ModalDeck {
        omega_rad_s: (0..modes)
            .map(|i| 2.0 * PI * 0.2 * (15f64).powf(i as f64 / (modes.max(2) - 1) as f64))
            .collect(),
        damping_ratio: vec![0.005; modes],
        x_m: x_m.clone(),
        width_m: 23.0,
        w: vec![0.0; nodes * modes],
        dw_dx: vec![0.0; nodes * modes],
        v: vec![0.0; nodes * modes],
        dv_dx: vec![0.0; nodes * modes],
        theta: vec![0.0; nodes * modes],
        detail_names: vec!["quarter".into(), "mid".into(), "three_quarter".into()],
        stress_mpa: vec![0.0; 3 * modes],
    };
    // Mass-normalised for a uniform 30 t/m deck (polar inertia 1.5e6 kg·m²/m).
    let (mass, inertia) = (30_000.0, 1.5e6);
    for i in 0..modes {
        let kind = i % 3;
        let order = (i / 3 + 1) as f64;
        let kx = order * PI / l;
        let amp = match kind {
            1 => (2.0 / (inertia * l)).sqrt(),
            _ => (2.0 / (mass * l)).sqrt(),
        };
        for (k, x) in x_m.iter().enumerate() {
            let (s, c) = ((kx * x).sin(), (kx * x).cos());
            let idx = k * modes + i;
            match kind {
                0 => {
                    deck.w[idx] = amp * s;
                    deck.dw_dx[idx] = amp * kx * c;
                }
                1 => deck.theta[idx] = amp * s,
                _ => {
                    deck.v[idx] = amp * s;
                    deck.dv_dx[idx] = amp * kx * c;
                }
            }
        }
        for (d, xd) in [0.25 * l, 0.5 * l, 0.75 * l].iter().enumerate() {
            let s = (kx * xd).sin();
            deck.stress_mpa[d * modes + i] = match kind {
                0 => 100.0 * amp * s,
                1 => 100.0 * 11.5 * amp * s,
                _ => 20.0 * amp * s,
            };
        }
    }
    deck
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Frýba's series in the quasi-static limit: α → 0 gives amplification 1 (the modal
    /// series of the static deflection converges to PL³/48EI as Σ 1/j⁴; with 60 terms the
    /// truncation is 1e-6 relative; the residual dynamic part at α = 0.001 is O(α) ≈ 1e-3).
    #[test]
    fn fryba_quasi_static_limit() {
        let d = fryba_amplification(0.001, 60, 0.0);
        assert!((d - 1.0).abs() < 2e-3, "{d}");
    }
}
