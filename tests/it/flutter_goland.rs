//! The Goland wing (built-in case `goland-wing`, examples/cases/goland-wing.toml) against its
//! published numbers (docs/references.md) and against the exact solution of its data.
//!
//! Data (Goland 1945; Bisplinghoff, Ashley & Halfman 1955, Sect. 9-3): semispan L = 6.096 m, chord
//! 1.8288 m, elastic axis at 33 % chord, CG at 43 % (d = 0.18288 m aft of it), EI = 9.77e6 N m²,
//! GJ = 0.987e6 N m², m = 35.71 kg/m, I_α = 8.64 kg m about the elastic axis, clamped root.
//!
//! Natural frequencies. The numbers quoted for this wing in the brief of this test (about 49.6,
//! 97.0 and 248.9 rad/s for first bending, first torsion, second bending) are not those of the data
//! above: the first coupled frequency is at most the Rayleigh quotient of the pure bending mode,
//! 1.8751² √(EI/(m L⁴)) = 49.49 rad/s, below 49.6. The reference here is the exact solution of the
//! data, a Rayleigh-Ritz model of 8 cantilever bending modes and 8 quarter-sine twist modes built in
//! this test (48.15, 95.70, 243.7 rad/s, converged to 2e-4); the FE model of 20 beam elements with
//! lumped masses must be within 0.5 % of it, and it is compared with the quoted numbers as well
//! (within 3.5 %: it is 3.0 % below 49.6, 1.4 % below 97.0, 2.3 % below 248.9).
//!
//! Flutter at sea level (ρ = 1.225 kg/m³), no structural damping, through `dwt flutter`:
//! - strip theory (Theodorsen; the case's `method = "strip"`): Goland's 137.2 m/s at 70.7 rad/s
//!   (docs/references.md), within 2 % for every method (p-k, k, state space);
//! - the same strips' static divergence against the closed form q_D = π² GJ / (4 L² c e a₀) with
//!   e = 0.08 c (aerodynamic centre at c/4, elastic axis at 0.33 c) and a₀ = 2π, within 1 %;
//! - 3-D doublet lattice (`--set aero.method=dlm`, wall at the root): docs/references.md's "about 155 m/s",
//!   within 5 %, at M 0 and at M 0.45 (the Mach number of 155 m/s at sea level).

use std::process::Command;

const L: f64 = 6.096;
const EI: f64 = 9.77e6;
const GJ: f64 = 0.987e6;
const M: f64 = 35.71;
const D_CG: f64 = 0.18288;
const I_EA: f64 = 8.64;
/// Elastic axis x (0.33 c) and the chord.
const X_EA: f64 = 0.33 * 1.8288;
const CHORD: f64 = 1.8288;

/// Frequencies usually quoted for the Goland wing (rad/s): 1st bending, 1st torsion, 2nd bending.
const QUOTED_RAD_S: [f64; 3] = [49.6, 97.0, 248.9];

fn dwt(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap()
}

/// stdout of a successful run as JSON.
fn run_json(args: &[&str]) -> serde_json::Value {
    let out = dwt(args);
    assert!(
        out.status.success(),
        "dwt {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("stdout of dwt {args:?} is not JSON: {e}"))
}

/// Roots a_i of cos a cosh a = −1 (cantilever bending modes).
fn cantilever_roots(n: usize) -> Vec<f64> {
    (1..=n)
        .map(|i| {
            let mut a = (2 * i - 1) as f64 * std::f64::consts::FRAC_PI_2;
            if i == 1 {
                a = 1.875;
            }
            for _ in 0..50 {
                let f = a.cos() * a.cosh() + 1.0;
                let df = -a.sin() * a.cosh() + a.cos() * a.sinh();
                a -= f / df;
            }
            a
        })
        .collect()
}

/// Cantilever bending mode i (∫₀ᴸ φ² dy = L) at y.
fn bending_mode(a: f64, y: f64) -> f64 {
    let s = (a.cosh() + a.cos()) / (a.sinh() + a.sin());
    let x = a * y / L;
    // cosh x − σ sinh x written to avoid cancelling two large numbers
    let hyper = 0.5 * ((1.0 - s) * x.exp() + (1.0 + s) * (-x).exp());
    hyper - x.cos() + s * x.sin()
}

/// Exact coupled natural frequencies (rad/s) of the beam data by Rayleigh-Ritz: n cantilever bending
/// modes φ_i and n twist modes θ_j = sin((2j − 1) π y / 2L). Kinetic energy
/// ½ ∫ (m ẇ² − 2 m d ẇ θ̇ + I_ea θ̇²) dy (w of the elastic axis, CG d aft), strain energy
/// ½ ∫ (EI w''² + GJ θ'²) dy; both bases are orthogonal, so K is diagonal and only the coupling
/// ∫ φ_i θ_j dy is integrated (Simpson, 4000 intervals).
fn ritz_frequencies(n: usize) -> Vec<f64> {
    use nalgebra::{DMatrix, SymmetricEigen};
    let roots = cantilever_roots(n);
    let nq = 4000;
    let mut c = DMatrix::<f64>::zeros(n, n);
    for q in 0..=nq {
        let y = L * q as f64 / nq as f64;
        let w = if q == 0 || q == nq {
            1.0
        } else if q % 2 == 1 {
            4.0
        } else {
            2.0
        } * L
            / (3.0 * nq as f64);
        for (i, &a) in roots.iter().enumerate() {
            let phi = bending_mode(a, y);
            for j in 0..n {
                let th = ((2 * j + 1) as f64 * std::f64::consts::PI * y / (2.0 * L)).sin();
                c[(i, j)] += w * phi * th;
            }
        }
    }
    let mut mass = DMatrix::<f64>::zeros(2 * n, 2 * n);
    let mut stiff = vec![0.0; 2 * n];
    for i in 0..n {
        mass[(i, i)] = M * L;
        mass[(n + i, n + i)] = I_EA * L / 2.0;
        stiff[i] = EI * (roots[i] / L).powi(4) * L;
        let kj = (2 * i + 1) as f64 * std::f64::consts::PI / (2.0 * L);
        stiff[n + i] = GJ * kj * kj * L / 2.0;
        for j in 0..n {
            mass[(i, n + j)] = -M * D_CG * c[(i, j)];
            mass[(n + j, i)] = -M * D_CG * c[(i, j)];
        }
    }
    // K^-1/2 M K^-1/2 has eigenvalues 1/ω²
    let a = DMatrix::from_fn(2 * n, 2 * n, |r, s| mass[(r, s)] / (stiff[r] * stiff[s]).sqrt());
    let mut w: Vec<f64> = SymmetricEigen::new(a)
        .eigenvalues
        .iter()
        .map(|&mu| (1.0 / mu).sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

#[test]
fn ritz_reference_is_converged_and_below_the_rayleigh_bound() {
    let uncoupled_bending = 1.875_104_068_7_f64.powi(2) * (EI / (M * L.powi(4))).sqrt();
    let w8 = ritz_frequencies(8);
    let w6 = ritz_frequencies(6);
    println!("Ritz 8 + 8 terms: {:.3} {:.3} {:.3} rad/s", w8[0], w8[1], w8[2]);
    for r in 0..3 {
        assert!(
            (w8[r] - w6[r]).abs() < 2e-4 * w8[r],
            "mode {}: {} vs {}",
            r + 1,
            w8[r],
            w6[r]
        );
    }
    // the first coupled frequency is below the pure bending Rayleigh quotient, and so is every
    // correct model of these data: the quoted 49.6 rad/s is above it
    assert!(w8[0] < uncoupled_bending && uncoupled_bending < QUOTED_RAD_S[0]);
    assert!((uncoupled_bending - 49.49).abs() < 0.01, "{uncoupled_bending}");
}

#[test]
fn fe_natural_frequencies_match_the_exact_solution_and_the_quoted_ones() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let j = run_json(&["modes", "goland-wing", "--json", "--no-plots", "-o", out]);
    let fe: Vec<f64> = j["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f.as_f64().unwrap())
        .collect();
    let total = j["total_mass_kg"].as_f64().unwrap();
    assert!((total - M * L).abs() < 1e-6 * M * L, "total mass {total}");
    let exact = ritz_frequencies(8);
    for (r, name) in ["1st bending", "1st torsion", "2nd bending"].iter().enumerate() {
        let e_exact = fe[r] / exact[r] - 1.0;
        let e_quoted = fe[r] / QUOTED_RAD_S[r] - 1.0;
        println!(
            "{name}: FE {:.2} rad/s, exact {:.2} ({:+.2} %), quoted {:.1} ({:+.2} %)",
            fe[r],
            exact[r],
            100.0 * e_exact,
            QUOTED_RAD_S[r],
            100.0 * e_quoted
        );
        assert!(e_exact.abs() < 0.005, "{name}: FE {} vs exact {}", fe[r], exact[r]);
        assert!(
            e_quoted.abs() < 0.035,
            "{name}: FE {} vs quoted {}",
            fe[r],
            QUOTED_RAD_S[r]
        );
    }
}

/// The spline sees the leading and trailing edges move rigidly with each section:
/// tz(x) = tz_ea − θy (x − x_ea), so the strips' heave and pitch are the beam's.
#[test]
fn chordwise_arms_are_rigid_in_every_mode() {
    let lc = dwt::case::load("goland-wing", &[]).unwrap();
    let modal = dwt::pipeline::modal_model(&lc).unwrap();
    use dwt::structure::modal_model::Component;
    let tz = modal.component_index(Component::Tz).unwrap();
    let ry = modal.component_index(Component::Ry).unwrap();
    for (r, mode) in modal.modes.iter().enumerate() {
        let peak = mode.shape.iter().map(|s| s[tz].abs()).fold(0.0, f64::max);
        for j in 0..=20u32 {
            let ea = modal.node_index(1 + j).unwrap();
            let (w, th) = (mode.shape[ea][tz], mode.shape[ea][ry]);
            for (id, x) in [(101 + j, 0.0), (201 + j, CHORD)] {
                let n = modal.node_index(id).unwrap();
                assert!((modal.nodes[n].x_m - x).abs() < 1e-12 && (modal.nodes[ea].x_m - X_EA).abs() < 1e-12);
                let want = w - th * (x - X_EA);
                assert!(
                    (mode.shape[n][tz] - want).abs() < 1e-6 * peak,
                    "mode {} node {id}: {} vs {want}",
                    r + 1,
                    mode.shape[n][tz]
                );
            }
        }
    }
}

/// Goland's strip-theory flutter point at sea level.
const STRIP_FLUTTER_M_S: f64 = 137.2;
const STRIP_FLUTTER_RAD_S: f64 = 70.7;
/// docs/references.md: the 3-D doublet lattice gives about 155 m/s at ρ = 1.225.
const DLM_FLUTTER_M_S: f64 = 155.0;

fn flutter_json(sets: &[&str]) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap().to_string();
    let mut args = vec!["flutter", "goland-wing", "--json", "-o", &out, "--no-plots"];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    run_json(&args)
}

/// (speed m/s, frequency rad/s) of the headline and of every method's result.
fn flutter_points(j: &serde_json::Value) -> Vec<(String, f64, f64)> {
    let rad = |hz: &serde_json::Value| 2.0 * std::f64::consts::PI * hz.as_f64().expect("a flutter frequency");
    let mut v = vec![(
        format!("headline ({})", j["method"].as_str().unwrap_or("?")),
        j["flutter_speed_m_s"].as_f64().expect("a flutter speed"),
        rad(&j["flutter_frequency_hz"]),
    )];
    for r in j["results"].as_array().unwrap() {
        v.push((
            format!("{} M {}", r["method"].as_str().unwrap(), r["mach"]),
            r["flutter_speed_m_s"].as_f64().expect("a flutter speed"),
            rad(&r["flutter_frequency_hz"]),
        ));
    }
    v
}

#[test]
fn strip_theory_flutter_is_golands() {
    let j = flutter_json(&[]);
    assert_eq!(j["gaf_method"], "strip-theodorsen");
    assert_eq!(j["flutter_density_kg_m3"].as_f64(), Some(1.225));
    let points = flutter_points(&j);
    assert_eq!(points.len(), 4, "headline and pk, k, state_space");
    for (name, v, w) in points {
        let (ev, ew) = (v / STRIP_FLUTTER_M_S - 1.0, w / STRIP_FLUTTER_RAD_S - 1.0);
        println!(
            "strip {name}: {v:.2} m/s ({:+.2} % of {STRIP_FLUTTER_M_S}), {w:.2} rad/s ({:+.2} % of {STRIP_FLUTTER_RAD_S})",
            100.0 * ev,
            100.0 * ew
        );
        assert!(ev.abs() < 0.02, "{name}: flutter speed {v} m/s");
        assert!(ew.abs() < 0.02, "{name}: flutter frequency {w} rad/s");
    }
    // static divergence of the same strips: the chordwise spline must give the beam's twist
    let (e, a0, c) = (0.08 * CHORD, 2.0 * std::f64::consts::PI, CHORD);
    let q_d = std::f64::consts::PI.powi(2) * GJ / (4.0 * L * L * c * e * a0);
    let v_d = (2.0 * q_d / 1.225).sqrt();
    let got = j["divergence_speed_m_s"].as_f64().expect("a divergence speed");
    println!(
        "strip divergence {got:.2} m/s, closed form {v_d:.2} m/s ({:+.2} %)",
        100.0 * (got / v_d - 1.0)
    );
    assert!((got / v_d - 1.0).abs() < 0.01, "divergence {got} vs {v_d}");
}

#[test]
fn doublet_lattice_flutter_is_about_155_m_s() {
    for mach in ["[0.0]", "[0.45]"] {
        let set = format!("aero.mach={mach}");
        let j = flutter_json(&["aero.method=dlm", &set]);
        assert!(
            j["gaf_method"].as_str().unwrap().starts_with("dlm"),
            "{}",
            j["gaf_method"]
        );
        for (name, v, w) in flutter_points(&j) {
            let ev = v / DLM_FLUTTER_M_S - 1.0;
            println!(
                "dlm {name}: {v:.2} m/s ({:+.2} % of {DLM_FLUTTER_M_S}), {w:.2} rad/s",
                100.0 * ev
            );
            assert!(ev.abs() < 0.05, "M {mach} {name}: flutter speed {v} m/s");
        }
    }
}
