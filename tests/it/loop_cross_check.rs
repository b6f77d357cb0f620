//! Issue 19: the loop's methods check each other and never fail silently. `dwt loop` runs the cheap methods
//! (frequency domain, eigenvalues, the sampled loop's eigenvalues) beside the one asked for and says on
//! stderr and in the JSON where they
//! differ by more than 1 % in speed or 2 % in frequency, or where one fails and another answers; the time
//! method names the key to change when it grows everywhere; round-off growth of an undamped mode is not
//! flutter; an unmet H∞ spec and heavy exciters are said. Held-out cases: the swept plate of the corpus and
//! the in-plane test wing (undamped as filed).

use crate::common::warnings;
use dwt::flutter::crossings::{drop_roundoff, roundoff_g, undamped_warning};
use dwt::flutter::{Branch, Crossing, CrossingKind, StructuralMatrices, VgPoint};
use serde_json::Value;
use std::process::{Command, Output};

const SWEPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/corpus/swept-plate.toml");
const INPLANE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/issue14-inplane-wing.toml");

fn dwt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap()
}

/// The JSON of a successful run and its stderr.
fn run_json(args: &[&str]) -> (Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap().to_string();
    let mut a: Vec<&str> = args.to_vec();
    a.extend(["--json", "-o", &d]);
    // no test here looks at the plots
    if args.first() == Some(&"loop") {
        a.push("--no-plots");
    }
    let out = dwt(&a);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{args:?}: {err}");
    (serde_json::from_slice(&out.stdout).unwrap(), err)
}

/// The in-plane test wing, 3 points, ideal actuation: the eigenvalues (minimum-state aero) and the
/// frequency domain (exact GAFs) differ by 1.5 % there. (The swept plate under 5 kg exciters was the premise
/// here until the controlled frequency domain carried the rig's own roots: its methods now agree,
/// tests/it/controlled_methods_agree.rs.)
const DISAGREE: [&str; 4] = ["loop", INPLANE, "--points", "3"];

/// max/min − 1 of the positive values.
fn spread(x: &[f64]) -> f64 {
    let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = x.iter().cloned().fold(0.0, f64::max);
    if x.len() > 1 {
        hi / lo - 1.0
    } else {
        0.0
    }
}

/// The cross-check's verdict recomputed from its per-method numbers: within the continuous methods
/// (frequency, eigen) or within the sampled ones (the sampled loop's eigenvalues, time), disagreement
/// beyond 1 % / 2 %; or a method without an answer where another has one.
fn should_warn(cc: &Value) -> bool {
    let m = cc["methods"].as_array().unwrap();
    let group = |sampled: bool| -> bool {
        let g: Vec<&Value> = m.iter().filter(|x| x["sampled"] == sampled).collect();
        let speeds: Vec<f64> = g.iter().filter_map(|x| x["speed_m_s"].as_f64()).collect();
        let freqs: Vec<f64> = g.iter().filter_map(|x| x["frequency_hz"].as_f64()).collect();
        spread(&speeds) > 0.01 || spread(&freqs) > 0.02
    };
    let any = m.iter().any(|x| x["speed_m_s"].is_f64());
    let missing = m.iter().any(|x| x["speed_m_s"].is_null());
    group(false) || group(true) || (missing && any)
}

#[test]
fn methods_that_disagree_are_said_on_stderr_and_in_the_json() {
    // the in-plane wing, 3 points: frequency 178.06 m/s at 18.24 Hz, eigen 175.43 m/s at 18.51 Hz
    let (v, err) = run_json(&DISAGREE);
    let cc = &v["cross_check"];
    assert_eq!(cc["asked"], "frequency");
    let names: Vec<&str> = cc["methods"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["method"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["frequency", "eigen", "sampled"]);
    // the frequency entry is the headline; the eigen entry is what `--method eigen` answers alone
    let m = cc["methods"].as_array().unwrap();
    assert_eq!(m[0]["speed_m_s"], v["flutter_speed_m_s"]);
    let (e, _) = run_json(&[&DISAGREE[..], &["--method", "eigen"]].concat());
    assert_eq!(m[1]["speed_m_s"], e["flutter_speed_m_s"]);
    assert_eq!(e["cross_check"]["asked"], "eigen");
    assert!(
        should_warn(cc),
        "premise: the methods disagree on this held-out loop: {cc}"
    );
    let w = warnings(&v);
    let line = w
        .iter()
        .find(|w| w.contains("disagree"))
        .expect("a disagreement warning");
    assert!(err.contains(line.as_str()), "stderr: {err}");
    assert_eq!(cc["agree"], false);
    let sv = cc["speed_spread"].as_f64().unwrap();
    let want = spread(&[m[0]["speed_m_s"].as_f64().unwrap(), m[1]["speed_m_s"].as_f64().unwrap()]);
    assert!((sv - want).abs() < 1e-12, "{sv} vs {want}");
    // the paper plate's methods agree: no warning, agree = true
    let (p, perr) = run_json(&["loop", "paper-plate"]);
    assert!(!should_warn(&p["cross_check"]), "{}", p["cross_check"]);
    assert_eq!(p["cross_check"]["agree"], true);
    assert!(warnings(&p).is_empty() && !perr.contains("warning"), "{perr}");
}

#[test]
fn a_loop_that_flutters_off_the_references_frequency_is_said() {
    // paper plate, EfI: 3 points flutter at 8.19 Hz against the reference's 8.75 Hz (-6.4 %), 4 points at
    // 8.77 Hz (+0.2 %); the warning's numbers are the JSON's and the limit is the placement's admission
    for (j, warns) in [("3", true), ("4", false)] {
        let (v, err) = run_json(&["loop", "paper-plate", "--points", j]);
        let (f, r) = (
            v["flutter_frequency_hz"].as_f64().unwrap(),
            v["reference_frequency_hz"].as_f64().unwrap(),
        );
        assert_eq!(
            (f / r - 1.0).abs() > dwt::placement::BRANCH_FREQUENCY_TOLERANCE,
            warns,
            "{j}: {f} Hz against {r} Hz"
        );
        let w: Vec<String> = warnings(&v).into_iter().filter(|w| w.starts_with("branch:")).collect();
        assert_eq!(w.len(), usize::from(warns), "{j}: {w:?}");
        if warns {
            let want = format!(
                "{f:.3} Hz, {:+.2} % from the reference's {r:.3} Hz",
                100.0 * (f / r - 1.0)
            );
            assert!(
                w[0].contains(&want) && w[0].contains("--placement spillover"),
                "{}",
                w[0]
            );
            assert!(err.contains(&w[0]), "{err}");
        }
    }
}

#[test]
fn a_method_that_fails_where_another_answers_is_said_with_what_it_saw() {
    // swept plate, 3 points: the frequency domain answers, the eigenvalues see a root growing at 10 m/s
    let (v, err) = run_json(&["loop", SWEPT, "--points", "3"]);
    assert!(v["flutter_speed_m_s"].as_f64().is_some());
    let cc = &v["cross_check"];
    let eigen = &cc["methods"][1];
    assert_eq!(eigen["method"], "eigen");
    if eigen["speed_m_s"].is_null() {
        let why = eigen["error"].as_str().expect("a failed method says why");
        assert!(warnings(&v).iter().any(|w| w.starts_with("eigen:") && w.contains(why)));
        assert!(err.contains(why), "{err}");
    }
    let method_warnings = warnings(&v).iter().filter(|w| !w.starts_with("branch:")).count();
    assert_eq!(should_warn(cc), method_warnings > 0, "{cc}");
    // asked alone, the eigen method's refusal says what it saw and what to change, not "lower the range"
    let out = dwt(&[
        "loop",
        SWEPT,
        "--points",
        "3",
        "--method",
        "eigen",
        "-o",
        tempfile::tempdir().unwrap().path().to_str().unwrap(),
    ]);
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        for want in [
            "10.0 m/s",
            "root at",
            "nearest structural mode",
            "Without air (ρ = 0)",
            "frequency answers",
        ] {
            assert!(err.contains(want), "{want}: {err}");
        }
        assert!(err.contains("loop.aero_lags") || err.contains("[control]"), "{err}");
        assert!(!err.contains("lower the speed range"), "{err}");
        assert_eq!(message_lines(&err), 1, "{err}");
    }
}

#[test]
fn roundoff_growth_of_an_undamped_mode_is_not_flutter() {
    // the in-plane wing as filed has ζ = 0: its in-plane modes are neutral up to round-off (the eigenvalues
    // saw +1e-10 1/s at 206 Hz and refused at 20 m/s); damped at 2 % it flutters near 180 m/s
    // 8 lags: with the default 6 the loop's aero fit misses its hold-out check on this wing and eigen refuses
    let lags = "loop.aero_lags=8";
    let (u, err) = run_json(&["loop", INPLANE, "--method", "eigen", "--set", lags]);
    let (d, _) = run_json(&[
        "loop",
        INPLANE,
        "--method",
        "eigen",
        "--set",
        lags,
        "--set",
        "fe.damping_ratio=0.02",
    ]);
    let (vu, vd) = (
        u["flutter_speed_m_s"].as_f64().unwrap(),
        d["flutter_speed_m_s"].as_f64().unwrap(),
    );
    // structural damping only stabilises: undamped flutters a little lower, not at a spurious speed
    assert!(vu <= vd * 1.001 && vu > 0.95 * vd, "undamped {vu} vs damped {vd}");
    // on the flutter mechanism (the exact-aero frequency domain's, within 10 %), not at the 206 Hz round-off
    let (fu, ff) = (
        u["flutter_frequency_hz"].as_f64().unwrap(),
        u["cross_check"]["methods"][0]["frequency_hz"].as_f64().unwrap(),
    );
    assert!((fu / ff - 1.0).abs() < 0.1, "{fu} Hz vs frequency domain {ff} Hz");
    assert!(
        u["growth_tolerance_1_s"].as_f64().unwrap() == 0.0,
        "ζ = 0: only the g floor"
    );
    assert!(d["growth_tolerance_1_s"].as_f64().unwrap() > 0.0);
    let undamped = |v: &Value| warnings(v).iter().any(|w| w.contains("undamped"));
    assert!(undamped(&u) && err.contains("undamped"), "{err}");
    assert!(!undamped(&d));
}

/// A branch of `g` values at 10..: V-g points (frequency 10 Hz).
fn branch(mode: usize, g: &[f64]) -> Branch {
    Branch {
        mode,
        vacuum_frequency_hz: 10.0,
        points: g
            .iter()
            .enumerate()
            .map(|(i, g)| VgPoint {
                velocity_m_s: 10.0 * (i + 1) as f64,
                frequency_hz: 10.0,
                reduced_frequency: 0.1,
                damping_g: Some(*g),
                real_part_1_s: 0.5 * g * 2.0 * std::f64::consts::PI * 10.0,
                density_kg_m3: 1.225,
                converged: true,
                k_in_list: true,
            })
            .collect(),
        aero_free: false,
    }
}

fn crossing(mode: usize, v: f64) -> Crossing {
    Crossing {
        mode,
        kind: CrossingKind::Flutter,
        becomes_unstable: true,
        velocity_m_s: v,
        frequency_hz: 10.0,
        reduced_frequency: 0.1,
        density_kg_m3: 1.225,
        altitude_m: None,
        participation: vec![],
        nearest_branch_mode: None,
        k_in_list: true,
    }
}

/// Two modes at 10 and 20 Hz with damping ratio ζ.
fn structure(zeta: f64) -> dwt::flutter::structure::Structure {
    let w = [2.0 * std::f64::consts::PI * 10.0, 2.0 * std::f64::consts::PI * 20.0];
    StructuralMatrices {
        mass: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
        damping: vec![vec![2.0 * zeta * w[0], 0.0], vec![0.0, 2.0 * zeta * w[1]]],
        stiffness: vec![vec![w[0] * w[0], 0.0], vec![0.0, w[1] * w[1]]],
    }
    .build()
    .unwrap()
}

#[test]
fn crossings_within_roundoff_of_zero_are_dropped_relative_to_the_structures_damping() {
    // mode 1 wanders ±1e-12 about zero (round-off), mode 2 crosses from −1e-3 to +1e-3 (flutter)
    let br = [branch(1, &[-1e-12, 1e-12, -1e-12]), branch(2, &[-2e-3, -1e-3, 1e-3])];
    for zeta in [0.0, 0.015] {
        let st = structure(zeta);
        // the threshold: 1e-3 of the least structural g = 2ζ, floored at 1e-9 for an undamped structure
        let tol = roundoff_g(&st);
        assert!((tol - (1e-3 * 2.0 * zeta).max(1e-9)).abs() < 1e-15, "{tol}");
        let mut cr = vec![crossing(1, 15.0), crossing(2, 25.0)];
        let mut w = Vec::new();
        drop_roundoff(&st, &br, &mut cr, &mut w);
        assert_eq!(cr.len(), 1, "{cr:?}");
        assert_eq!(cr[0].mode, 2);
        assert!(w.iter().any(|w| w.contains("round-off")), "{w:?}");
        assert_eq!(undamped_warning(&st).is_some(), zeta == 0.0);
    }
    // a damped structure's threshold (3e-5 at ζ = 1.5 %) drops a hump of 1e-5 the undamped floor keeps
    let small = [branch(1, &[-1e-5, 1e-5, 2e-5])];
    for (zeta, kept) in [(0.0, 1), (0.015, 0)] {
        let mut cr = vec![crossing(1, 15.0)];
        drop_roundoff(&structure(zeta), &small, &mut cr, &mut Vec::new());
        assert_eq!(cr.len(), kept, "ζ = {zeta}");
    }
}

#[test]
fn the_time_method_never_answers_none_silently() {
    // swept plate, 2 points: the time-domain loop grew at every speed and answered "none", exit 0, before.
    // It is the loop as sampled at 10 kHz, whose transition matrix turns unstable on a ~130 Hz spillover
    // root at about 51 m/s, far below the continuous loop's 72.5 m/s: the time method answers that, within
    // 1 % of the sampled loop's eigenvalues, and says why it is not the continuous answer
    let (v, err) = run_json(&["loop", SWEPT, "--points", "2", "--method", "time"]);
    let m = v["cross_check"]["methods"].as_array().unwrap();
    let speed = |name: &str| {
        m.iter()
            .find(|x| x["method"] == name)
            .and_then(|x| x["speed_m_s"].as_f64())
            .unwrap_or_else(|| panic!("{name}: {m:?}"))
    };
    let (vt, vs, ve) = (speed("time"), speed("sampled"), speed("eigen"));
    assert!((vt / vs - 1.0).abs() < 0.01, "time {vt} against sampled {vs}");
    assert!(
        vs < 0.9 * ve,
        "premise: the sampling moves the onset ({vs} against {ve})"
    );
    let w = warnings(&v);
    let line = w
        .iter()
        .find(|w| w.starts_with("sampling:"))
        .expect("a sampling warning");
    for want in [format!("{vs:.2} m/s"), format!("{ve:.2} m/s"), "--points".to_string()] {
        assert!(line.contains(&want), "{want}: {line}");
    }
    assert!(err.contains(line.as_str()), "{err}");
    // thin plate, 2 points: the sampled loop is unstable from the start of the range, so there is nothing to
    // bisect for: one error line with the root it saw, nothing on stdout
    let dir = tempfile::tempdir().unwrap();
    let thin = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/corpus/thin-plate.toml");
    let out = dwt(&[
        "loop",
        thin,
        "--points",
        "2",
        "--method",
        "time",
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(out.stdout.is_empty());
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("dwt: error:")).collect();
    assert_eq!(errors.len(), 1, "{err}");
    for want in [
        "time:",
        "as sampled every 0.1 ms",
        "unstable already",
        "Hz growing at",
        "eigen answers",
        "--points",
    ] {
        assert!(errors[0].contains(want), "{want}: {err}");
    }
    assert_eq!(message_lines(&err), 1, "{err}");
    // with 4 points it finds the onset: every rate it measured below the answer decays, every one above grows
    let (v, _) = run_json(&["loop", SWEPT, "--points", "4", "--method", "time"]);
    let t = &v["time"];
    assert_eq!(t["outcome"], "onset");
    let vf = v["flutter_speed_m_s"].as_f64().unwrap();
    let rates = t["growth_rates"].as_array().unwrap();
    // (a rate within round-off of zero, at most the tolerance, counts as decay)
    let tol = v["growth_tolerance_1_s"].as_f64().unwrap();
    assert_eq!(rates.len() as u64, t["runs"].as_u64().unwrap());
    for r in rates {
        // a run that blew up (not finite) is written as null: it grew
        let (s, g) = (r[0].as_f64().unwrap(), r[1].as_f64().unwrap_or(f64::INFINITY));
        assert!((s < vf) == (g <= tol), "{s} m/s: {g} 1/s against the onset {vf}");
    }
    // and it agrees with the frequency domain within 1 % (it is in the cross-check beside it, with the
    // sampled loop's answer)
    let m = v["cross_check"]["methods"].as_array().unwrap();
    let vfreq = m[0]["speed_m_s"].as_f64().unwrap();
    assert!((vf / vfreq - 1.0).abs() < 0.01, "{vf} vs {vfreq}");
    assert_eq!(m.last().unwrap()["method"], "time");
}

#[test]
fn controlled_frequency_domain_agrees_with_the_eigenvalues_on_a_light_model_and_unmet_specs_are_said() {
    // the swept plate (5 kg) with three 0.66 kg exciters from 40 m/s: the frequency domain carries the force
    // loop T(iω) of the whole rig (rods, coils, controller); the eigenvalues the linear loop with its RFA
    let (v, err) = run_json(&[
        "loop",
        SWEPT,
        "--points",
        "3",
        "--set",
        "flutter.velocity_range_m_s=[40.0, 200.0]",
        "--actuation",
        "controlled",
    ]);
    let m = v["cross_check"]["methods"].as_array().unwrap();
    let (f, e) = (m[0]["speed_m_s"].as_f64().unwrap(), m[1]["speed_m_s"].as_f64().unwrap());
    assert!((f / e - 1.0).abs() < 0.01, "frequency {f} vs eigen {e}");
    let (ff, fe) = (
        m[0]["frequency_hz"].as_f64().unwrap(),
        m[1]["frequency_hz"].as_f64().unwrap(),
    );
    assert!((ff / fe - 1.0).abs() < 0.02, "{ff} Hz vs {fe} Hz");
    // its H∞ spec is not met (γ ≈ 1.2): said in the JSON and on stderr
    let c = &v["controller"];
    assert!(c["hinf_norm"].as_f64().unwrap() > 1.0);
    assert_eq!(c["spec_met"], false);
    let w = warnings(&v);
    let spec = w
        .iter()
        .find(|w| w.contains("does not meet its spec"))
        .expect("the unmet spec is said");
    assert!(err.contains(spec.as_str()));
    // the rods' mass loads every mode at least as much as its modal mass: said, with the numbers
    let loads = v["exciter_mass_loading"].as_array().unwrap();
    for l in loads {
        let (e, mm, r) = (
            l["exciter_mass_kg"].as_f64().unwrap(),
            l["modal_mass_kg"].as_f64().unwrap(),
            l["ratio"].as_f64().unwrap(),
        );
        assert!((r - e / mm).abs() < 1e-12 * r.max(1.0));
    }
    assert!(loads.iter().any(|l| l["ratio"].as_f64().unwrap() >= 1.0));
    assert!(w.iter().any(|w| w.contains("moving mass")), "{w:?}");
}

#[test]
fn the_controller_stage_reports_the_exciters_mass_and_an_unmet_spec() {
    let (a, err) = run_json(&["controller", "paper-plate"]);
    assert_eq!(a["spec_met"], true);
    assert!(warnings(&a).is_empty() && !err.contains("warning"), "{err}");
    // Σ m φ² is linear in the rods' mass: twice the mass, twice the load, same modal masses
    let (b, _) = run_json(&["controller", "paper-plate", "--set", "exciter_defaults.mass_kg=1.32"]);
    let (la, lb) = (
        a["exciter_mass_loading"].as_array().unwrap(),
        b["exciter_mass_loading"].as_array().unwrap(),
    );
    assert_eq!(la.len(), lb.len());
    for (x, y) in la.iter().zip(lb) {
        let (ex, ey) = (
            x["exciter_mass_kg"].as_f64().unwrap(),
            y["exciter_mass_kg"].as_f64().unwrap(),
        );
        assert!(ex > 0.0 && (ey / ex - 2.0).abs() < 1e-9, "{ex} {ey}");
        assert_eq!(x["modal_mass_kg"], y["modal_mass_kg"]);
    }
    // a control-effort weight the exciters cannot meet: γ > 1, said in the JSON, on stderr and in the text
    let (c, err) = run_json(&["controller", "paper-plate", "--set", "control.w_u.gain=5"]);
    assert!(c["hinf_norm"].as_f64().unwrap() > 1.0);
    assert_eq!(c["spec_met"], false);
    assert!(warnings(&c).iter().any(|w| w.contains("does not meet its spec")));
    assert!(err.contains("does not meet its spec"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let out = dwt(&[
        "controller",
        "paper-plate",
        "--set",
        "control.w_u.gain=5",
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("spec NOT MET"));
}

#[test]
fn flutter_methods_that_disagree_are_warned() {
    // the in-plane wing at M 0.3: p-k and k 163 m/s, the state space elsewhere (issue 19)
    let (v, err) = run_json(&["flutter", INPLANE, "--set", "aero.mach=[0.3]", "--no-plots"]);
    let r = v["results"].as_array().unwrap();
    let speeds: Vec<f64> = r.iter().filter_map(|x| x["flutter_speed_m_s"].as_f64()).collect();
    let freqs: Vec<f64> = r.iter().filter_map(|x| x["flutter_frequency_hz"].as_f64()).collect();
    let disagree = spread(&speeds) > 0.01 || spread(&freqs) > 0.02 || speeds.len() < r.len();
    assert!(disagree, "premise: the methods disagree here: {speeds:?} {freqs:?}");
    let w = warnings(&v);
    let line = w
        .iter()
        .find(|w| w.contains("disagree") || w.contains("finds no flutter"))
        .expect("warned");
    assert!(err.contains(line.as_str()), "{err}");
    assert!(line.contains("state_space") && line.contains("pk"), "{line}");
}

/// Lines of stderr other than progress ("dwt: <stage>" lines when stderr is not a terminal).
fn message_lines(err: &str) -> usize {
    let progress =
        |l: &&str| l.starts_with("dwt: ") && !l.starts_with("dwt: error:") && !l.starts_with("dwt: warning:");
    err.trim().lines().filter(|l| !progress(l)).count()
}
