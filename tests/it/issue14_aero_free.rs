//! Issue 14, "onsets that are real": a branch the air does not touch (Q row and column nil, no
//! structural damping) is "neutral, aero-free", and the round-off sign changes of its damping are
//! no flutter onset, in p-k, k and state space.
//!
//! 1. The Hodges & Pierce typical section (U_F/(b ω_θ) = 2.184, docs/references.md) with a third,
//!    uncoupled mode whose Q₃₃ is manufactured to give it aerodynamic damping changing sign at
//!    70 m/s, far below the real onset (109.2 m/s). At 1e-12 of the largest Q element that is
//!    round-off and the onset stays Hodges & Pierce's; at 1e-6 it is weak but real coupling, and
//!    the 70 m/s single-mode onset is reported (the tolerance is relative, not a blanket filter).
//! 2. A cantilever plate wing with membrane DOFs free (tests/data/issue14-inplane-wing.toml): its
//!    in-plane mode 7 is listed as neutral, aero-free; p-k and k give the same onset.

use dwt::aero::gaf::{ComplexMatrix, GafSet, GAF_FORMAT};
use dwt::aero::rfa::{fit_gaf_set, RfaSettings};
use dwt::aero::theodorsen::section_q;
use dwt::aero::C64;
use dwt::flutter::{solve, DensitySpec, FlutterInput, FlutterReport, FlutterSettings, Method, StructuralMatrices};
use nalgebra::DMatrix;
use serde_json::Value;
use std::f64::consts::PI;
use std::process::Command;

const RHO: f64 = 1.225;
const OMEGA_THETA: f64 = 50.0;
/// The third mode's frequency (rad/s) and the velocity at which its manufactured damping flips.
const OMEGA_3: f64 = 80.0;
const V_FALSE: f64 = 70.0;

/// Section (h/b, α) plus an uncoupled mode 3; Q₃₃ = ε q_max (1 + i k (k₀ − k)), k₀ = ω₃ b / V_FALSE.
fn section_with_third_mode(eps: f64) -> (StructuralMatrices, GafSet) {
    let (a, x_th, mu, r2, sigma) = (-0.2, 0.1, 20.0, 0.24, 0.4);
    let mb2 = mu * PI * RHO;
    let mut mass = vec![vec![0.0; 3]; 3];
    let mut stiffness = vec![vec![0.0; 3]; 3];
    mass[0][0] = mb2;
    mass[0][1] = -x_th * mb2;
    mass[1][0] = -x_th * mb2;
    mass[1][1] = r2 * mb2;
    mass[2][2] = mb2;
    stiffness[0][0] = mb2 * (sigma * OMEGA_THETA).powi(2);
    stiffness[1][1] = mb2 * r2 * OMEGA_THETA * OMEGA_THETA;
    stiffness[2][2] = mb2 * OMEGA_3 * OMEGA_3;
    let k: Vec<f64> = (0..=60).map(|i| 0.025 * i as f64).collect();
    let two: Vec<DMatrix<C64>> = k
        .iter()
        .map(|&k| {
            let s = section_q(k, a, 1.0);
            DMatrix::from_fn(2, 2, |i, j| s[(i, j)])
        })
        .collect();
    let q_max = two.iter().flat_map(|m| m.iter().map(|z| z.norm())).fold(0.0, f64::max);
    let k0 = OMEGA_3 / V_FALSE;
    let q = vec![k
        .iter()
        .zip(&two)
        .map(|(&k, s)| {
            let mut m = DMatrix::<C64>::zeros(3, 3);
            m.view_mut((0, 0), (2, 2)).copy_from(s);
            m[(2, 2)] = C64::new(1.0, k * (k0 - k)) * (eps * q_max);
            ComplexMatrix::from_matrix(&m)
        })
        .collect()];
    let structure = StructuralMatrices {
        mass,
        damping: vec![vec![0.0; 3]; 3],
        stiffness,
    };
    let gaf = GafSet {
        format: GAF_FORMAT.into(),
        method: "strip-theodorsen".into(),
        b_ref_m: 1.0,
        mach: vec![0.0],
        k,
        n_modes: 3,
        mode_frequencies_hz: vec![],
        n_boxes: 0,
        q,
    };
    (structure, gaf)
}

fn solve_section(eps: f64) -> FlutterReport {
    let (structure, gaf) = section_with_third_mode(eps);
    let rfa = fit_gaf_set(&gaf, &RfaSettings::default()).unwrap();
    let set = FlutterSettings {
        density: DensitySpec::Fixed(RHO),
        velocities_m_s: (0..200).map(|i| 40.0 + 160.0 * i as f64 / 199.0).collect(),
        mach: vec![0.0],
        methods: vec![Method::Pk, Method::K, Method::StateSpace],
        k_points: 300,
        delay_s: 0.0,
    };
    let input = FlutterInput {
        structure: &structure,
        gaf: &gaf,
        rfa: Some(&rfa),
        settings: &set,
    };
    solve(&input, &|_, _, _| {}).unwrap()
}

#[test]
fn a_round_off_damping_sign_change_is_not_the_onset() {
    let report = solve_section(1e-12);
    assert_eq!(report.vacuum_frequencies_hz.len(), 3);
    assert!((report.vacuum_frequencies_hz[2] - OMEGA_3 / (2.0 * PI)).abs() < 1e-9);
    for r in &report.results {
        let name = r.method.name();
        // the manufactured sign change is there: mode 3's damping goes from < 0 to > 0 near 70 m/s
        let b3 = &r.branches[2];
        let g_at = |v: f64| {
            b3.points
                .iter()
                .min_by(|p, q| (p.velocity_m_s - v).abs().total_cmp(&(q.velocity_m_s - v).abs()))
                .and_then(|p| p.damping_g)
                .unwrap()
        };
        // (not in the state space: the minimum-state fit does not resolve a 1e-12 element)
        let flips = r.method != Method::StateSpace;
        if flips {
            assert!(
                g_at(50.0) < 0.0 && g_at(100.0) > 0.0,
                "{name}: {} {}",
                g_at(50.0),
                g_at(100.0)
            );
        }
        assert!(b3.aero_free, "{name}");
        assert_eq!(r.aero_free.len(), 1, "{name}: {:?}", r.aero_free);
        let e = &r.aero_free[0];
        assert!(e.mode == 3 && e.neutral, "{name}: {e:?}");
        // the sign change that would have been the 70 m/s headline was dropped
        assert!(!flips || e.ignored_crossings >= 1, "{name}: {e:?}");
        // relative in the mass-normalised in-vacuo basis (Q̃₃₃ = Q₃₃/m₃), so near, not at, 1e-12
        assert!(e.q_relative > 1e-14 && e.q_relative < 1e-11, "{name}: {}", e.q_relative);
        // the headline is Hodges & Pierce's 2.184 b ω_θ, not 70 m/s
        let f = r.flutter.as_ref().unwrap();
        let u = f.velocity_m_s / OMEGA_THETA;
        assert!((u / 2.184 - 1.0).abs() < 0.005, "{name}: U_F/(b ω_θ) = {u}");
        assert!(r.crossings.iter().all(|c| c.mode != 3), "{name}: {:?}", r.crossings);
        assert!(r.unstable_at_start.is_empty(), "{name}");
    }
}

#[test]
fn weak_real_coupling_is_still_flutter() {
    let report = solve_section(1e-6);
    for r in &report.results {
        let name = r.method.name();
        assert!(r.aero_free.is_empty(), "{name}: {:?}", r.aero_free);
        if r.method == Method::StateSpace {
            // the minimum-state fit weighs errors against the largest element: a 1e-6 element is
            // below its resolution, so it has no onset of its own to find
            continue;
        }
        // a single-mode onset where Im Q₃₃ changes sign: k = k₀, i.e. V = ω₃ b / k₀ to first order
        let f = r.flutter.as_ref().unwrap();
        assert_eq!(f.mode, 3, "{name}: {f:?}");
        assert!(
            (f.velocity_m_s / V_FALSE - 1.0).abs() < 1e-3,
            "{name}: {}",
            f.velocity_m_s
        );
    }
}

/// flutter.json and gaf.json of one `dwt flutter` run on the plate wing.
fn plate_wing_report() -> (Value, Value) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let case = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/issue14-inplane-wing.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_dwt"))
        .args(["flutter", case, "--json", "--no-plots", "-o", d])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let read =
        |f: &str| -> Value { serde_json::from_str(&std::fs::read_to_string(dir.path().join(f)).unwrap()).unwrap() };
    (read("flutter.json"), read("gaf.json"))
}

#[test]
fn plate_wing_in_plane_mode_is_neutral_aero_free_and_pk_agrees_with_k() {
    let (v, gaf) = plate_wing_report();
    let results = v["results"].as_array().unwrap();
    let by = |m: &str| results.iter().find(|r| r["method"] == m).unwrap();
    let onset = |m: &str| by(m)["flutter"]["velocity_m_s"].as_f64().unwrap();
    let (pk, k, ss) = (onset("pk"), onset("k"), onset("state_space"));
    // p-k and k meet exactly where g = 0; the state space carries the RFA's fit error
    assert!((pk - k).abs() < 1e-3 * k, "p-k {pk} vs k {k}");
    assert!((ss - k).abs() < 5e-3 * k, "state space {ss} vs k {k}");
    for m in ["pk", "k", "state_space"] {
        let r = by(m);
        assert_eq!(r["flutter"]["mode"], 2, "{m}: the bending-torsion branch");
        let free = r["aero_free"].as_array().unwrap();
        assert_eq!(free.len(), 1, "{m}: {free:?}");
        assert_eq!(free[0]["mode"], 7, "{m}");
        assert_eq!(free[0]["neutral"], true, "{m}");
        assert!(free[0]["q_relative"].as_f64().unwrap() < 1e-9, "{m}");
        assert!(r["unstable_at_start"].as_array().unwrap().is_empty(), "{m}");
        let b7 = &r["branches"][6];
        assert_eq!(b7["aero_free"], true, "{m}");
        // and the air really does not touch it: no damping beyond round-off anywhere
        for p in b7["points"].as_array().unwrap() {
            assert!(p["damping_g"].as_f64().unwrap().abs() < 1e-12, "{m}: {p}");
        }
    }
    // independent of the classification: mode 7's GAF row and column are nil, every other mode's is not
    let q = &gaf["q"][0];
    let n = gaf["n_modes"].as_u64().unwrap() as usize;
    let mag = |kq: &Value, i: usize, j: usize| kq["re"][i][j].as_f64().unwrap().hypot(kq["im"][i][j].as_f64().unwrap());
    let q_max = q
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|kq| (0..n).flat_map(move |i| (0..n).map(move |j| mag(kq, i, j))))
        .fold(0.0, f64::max);
    for mode in 0..n {
        let row = q
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|kq| (0..n).map(move |j| mag(kq, mode, j).max(mag(kq, j, mode))))
            .fold(0.0, f64::max);
        if mode == 6 {
            assert!(row < 1e-9 * q_max, "mode 7: {row} of {q_max}");
        } else {
            assert!(row > 1e-4 * q_max, "mode {}: {row} of {q_max}", mode + 1);
        }
    }
}
