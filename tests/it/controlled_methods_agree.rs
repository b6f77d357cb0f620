//! Issue 19 item 3: with controlled exciters, `dwt loop`'s frequency domain (the p-k method over every root
//! of the coupled rig and its H∞ controller, exact GAFs, `closed_loop::coupled_pk`), its eigenvalues (the
//! linear loop with the minimum-state aero fit) and its time domain (the loop as sampled, stepped) are three
//! methods that share only the structure, the rig and the GAF table; they must agree within 1 % in speed
//! (2 % in frequency between the two continuous ones) on the paper plate, the experimental plate and corpus
//! plates under heavy exciters (moving mass 15-50 times the modal masses). The frequency domain used to
//! be f = T(iω) f_ref along the bare structure's branches, which missed the exciter-dominated roots: on the
//! delta plate with 2 kg exciters it answered 244.93 m/s at 40.42 Hz, where the loop flutters at 193.4 m/s,
//! 4.16 Hz. Where the rods dominate the modes and the H∞ spec is not met both are said (stderr, JSON); on
//! the paper plate neither is; `dwt study tracking` says an unmet spec too.

use crate::common::warnings;
use serde_json::Value;
use std::process::Command;

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/corpus");

/// The JSON and stderr of a successful `dwt loop ... --actuation controlled`.
fn controlled(args: &[&str]) -> (Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dwt"))
        .arg("loop")
        .args(args)
        .args([
            "--actuation",
            "controlled",
            "--json",
            "--no-plots",
            "-o",
            dir.path().to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{args:?}: {err}");
    (serde_json::from_slice(&out.stdout).unwrap(), err)
}

/// (speed, frequency) of one method of the cross-check; panics with what it said when it has no answer.
fn method(v: &Value, name: &str) -> (f64, Option<f64>) {
    let m = v["cross_check"]["methods"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["method"] == name)
        .unwrap_or_else(|| panic!("no {name} in {}", v["cross_check"]));
    let speed = m["speed_m_s"]
        .as_f64()
        .unwrap_or_else(|| panic!("{name} has no answer: {m}"));
    (speed, m["frequency_hz"].as_f64())
}

/// Frequency, eigen and time agree within 1 % in speed, frequency and eigen within 2 % in frequency
/// (the time method measures a growth rate, not a frequency).
fn assert_agree(case: &str, v: &Value) -> (f64, f64, f64) {
    let (f, ff) = method(v, "frequency");
    let (e, fe) = method(v, "eigen");
    let (t, _) = method(v, "time");
    for (name, x) in [("eigen", e), ("time", t)] {
        assert!(
            (x / f - 1.0).abs() < 0.01,
            "{case}: {name} {x} m/s against frequency {f} m/s"
        );
    }
    let (ff, fe) = (ff.unwrap(), fe.unwrap());
    // a divergence (0 Hz) is the same real root in both
    assert!(
        (ff - fe).abs() <= 0.02 * fe.abs().max(1e-9) || (ff == 0.0 && fe == 0.0),
        "{case}: {ff} Hz against eigen {fe} Hz"
    );
    // the headline is the method asked for
    assert_eq!(v["flutter_speed_m_s"].as_f64(), Some(t), "{case}");
    (f, e, t)
}

fn says(v: &Value, err: &str, what: &str) -> bool {
    let w = warnings(v);
    match w.iter().find(|w| w.contains(what)) {
        Some(line) => {
            assert!(err.contains(line.as_str()), "the JSON's warning is on stderr: {err}");
            true
        }
        None => false,
    }
}

#[test]
fn paper_and_experimental_plates_agree_and_warn_of_nothing() {
    for case in ["paper-plate", "experimental-plate"] {
        let (v, err) = controlled(&[case, "--method", "time"]);
        assert_agree(case, &v);
        // the bare-branch continuation is not offered as a controlled answer
        assert!(v["continuation_speed_m_s"].is_null(), "{case}");
        assert!(v["bare_branch_continuation_speed_m_s"].as_f64().is_some(), "{case}");
        // light exciters against the plates' modes, a spec met: nothing to say
        assert_eq!(v["controller"]["spec_met"], true, "{case}");
        assert!(v["controller"]["hinf_norm"].as_f64().unwrap() <= 1.0);
        assert!(!says(&v, &err, "moving mass"), "{case}: {err}");
        assert!(!says(&v, &err, "does not meet its spec"), "{case}: {err}");
        let loads = v["exciter_mass_loading"].as_array().unwrap();
        assert!(!loads.is_empty());
        assert!(
            loads.iter().all(|l| l["ratio"].as_f64().unwrap() < 1.0),
            "{case}: {loads:?}"
        );
    }
}

#[test]
fn heavy_exciters_on_corpus_plates_agree_and_are_said() {
    // (case, exciter mass kg): the delta plate flutters on an exciter-dominated root at 4.2 Hz; the
    // rectangular plate's rods make it diverge (a real root of the coupled loop)
    for (case, mass) in [("delta-plate", "2.0"), ("rect-plate", "5.0")] {
        let file = format!("{CORPUS}/{case}.toml");
        let set = format!("exciter_defaults.mass_kg={mass}");
        let (v, err) = controlled(&[&file, "--points", "3", "--set", &set, "--method", "time"]);
        assert_agree(case, &v);
        // the rods outweigh a mode: said with the numbers the JSON holds
        let loads = v["exciter_mass_loading"].as_array().unwrap();
        for l in loads {
            let (e, m, r) = (
                l["exciter_mass_kg"].as_f64().unwrap(),
                l["modal_mass_kg"].as_f64().unwrap(),
                l["ratio"].as_f64().unwrap(),
            );
            assert!((r - e / m).abs() <= 1e-12 * r.max(1.0), "{case}: {l}");
        }
        assert!(loads.iter().any(|l| l["ratio"].as_f64().unwrap() >= 1.0), "{case}");
        assert!(says(&v, &err, "moving mass"), "{case}: {err}");
        // these rods are more than the H∞ loop can cancel: γ > 1, said
        let c = &v["controller"];
        assert!(c["hinf_norm"].as_f64().unwrap() > 1.0, "{case}: {c}");
        assert_eq!(c["spec_met"], false, "{case}");
        assert!(says(&v, &err, "does not meet its spec"), "{case}: {err}");
    }
}

#[test]
fn the_swept_plate_under_5_kg_exciters_flutters_on_the_exciters_root_in_both_continuous_methods() {
    // the case: the bare structure's branches gave 70.58 m/s at 10.14 Hz, the eigenvalues
    // 51.86 m/s at 2.50 Hz (a root the force loop's poles start). The loop as sampled every 0.1 ms is
    // unstable from 40 m/s there (a 60 Hz root): the time method refuses and names a rate it checked
    // (40 kHz), at which the time domain meets the sampled loop's own eigenvalues.
    let file = format!("{CORPUS}/swept-plate.toml");
    let case = [
        file.as_str(),
        "--points",
        "3",
        "--set",
        "flutter.velocity_range_m_s=[40.0,200.0]",
        "--set",
        "exciter_defaults.mass_kg=5.0",
    ];
    let out = Command::new(env!("CARGO_BIN_EXE_dwt"))
        .arg("loop")
        .args(case)
        .args(["--actuation", "controlled", "--method", "time", "--no-plots", "-o"])
        .arg(tempfile::tempdir().unwrap().path())
        .output()
        .unwrap();
    let refusal = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{refusal}");
    let line = refusal
        .lines()
        .find(|l| l.starts_with("dwt: error:"))
        .unwrap_or_default();
    assert!(
        line.contains("as sampled every 0.1 ms is unstable already at 40 m/s")
            && line.contains("try --set control.sample_time_s=2.5e-5"),
        "{refusal}"
    );
    let faster = [
        &case[..],
        &["--set", "control.sample_time_s=2.5e-5", "--method", "time"],
    ]
    .concat();
    let (t, err_t) = controlled(&faster);
    let (vt, _) = method(&t, "time");
    let (vs, _) = method(&t, "sampled");
    assert!((vt / vs - 1.0).abs() < 0.01, "time {vt} against sampled {vs} m/s");
    let (e, _) = method(&t, "eigen");
    if (vs / e - 1.0).abs() > 0.01 {
        assert!(says(&t, &err_t, "sampling:"), "{err_t}");
    }
    let (v, err) = controlled(&case);
    let (f, ff) = method(&v, "frequency");
    let (e, fe) = method(&v, "eigen");
    let (ff, fe) = (ff.unwrap(), fe.unwrap());
    assert!((f / e - 1.0).abs() < 0.01, "frequency {f} vs eigen {e}");
    assert!((ff / fe - 1.0).abs() < 0.02, "{ff} Hz vs {fe} Hz");
    assert!(
        ff < 5.0,
        "the exciter-dominated root, not the structure's 10 Hz branch: {ff} Hz"
    );
    assert!(!says(&v, &err, "disagree"), "{err}");
    assert!(
        says(&v, &err, "moving mass") && says(&v, &err, "does not meet its spec"),
        "{err}"
    );
}

#[test]
fn the_tracking_study_says_an_unmet_spec() {
    let run = |extra: &[&str]| -> (Value, String) {
        let dir = tempfile::tempdir().unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_dwt"))
            .args(["study", "tracking", "paper-plate"])
            .args(extra)
            .args(["--json", "-o", dir.path().to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(out.status.success(), "{extra:?}: {err}");
        (serde_json::from_slice(&out.stdout).unwrap(), err)
    };
    let (a, err) = run(&[]);
    assert_eq!(a["spec_met"], true);
    assert!(a["hinf_norm"].as_f64().unwrap() <= 1.0);
    assert!(warnings(&a).is_empty() && !err.contains("warning"), "{err}");
    // a control-effort weight the exciters cannot meet (as in the controller stage's test): γ > 1
    let (b, err) = run(&["--set", "control.w_u.gain=5"]);
    assert!(b["hinf_norm"].as_f64().unwrap() > 1.0);
    assert_eq!(b["spec_met"], false);
    assert!(says(&b, &err, "does not meet its spec"), "{err}");
}

/// Every corpus case and the Goland wing with the case's own exciters, 3 points, the time method asked
/// for: the continuous methods (frequency, eigen) agree within 1 % in speed, and the sampled ones (the
/// sampled loop's eigenvalues, time) too, or `dwt loop` says they disagree; a sampling that moves the onset
/// more than 1 % from the eigenvalues is said; a loop unstable as sampled at the start of the range is
/// refused in one line naming a faster `control.sample_time_s`, and at that rate the time method answers
/// and meets the sampled loop's eigenvalues (or says it does not).
fn controlled_corpus_case(case: &str) {
    let file = format!("{CORPUS}/{case}.toml");
    let spec = if std::path::Path::new(&file).exists() {
        file
    } else {
        case.to_string()
    };
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_dwt"))
            .args([
                "loop",
                &spec,
                "--points",
                "3",
                "--actuation",
                "controlled",
                "--method",
                "time",
                "--json",
                "--no-plots",
            ])
            .args(extra)
            .arg("-o")
            .arg(tempfile::tempdir().unwrap().path())
            .output()
            .unwrap()
    };
    let mut out = run(&[]);
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        let line = err.lines().find(|l| l.starts_with("dwt: error:")).unwrap_or_default();
        assert!(
            line.contains("as sampled every 0.1 ms is unstable already"),
            "{case}: {err}"
        );
        let rate = line
            .split("try --set control.sample_time_s=")
            .nth(1)
            .and_then(|r| r.split(';').next())
            .unwrap_or_else(|| panic!("{case}: no rate to try in {line}"));
        out = run(&["--set", &format!("control.sample_time_s={rate}")]);
        assert!(
            out.status.success(),
            "{case} at {rate} s: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    let speed = |name: &str| method(&v, name).0;
    let disagree_said = says(&v, &err, "methods disagree");
    for (a, b) in [("frequency", "eigen"), ("sampled", "time")] {
        let (x, y) = (speed(a), speed(b));
        assert!(
            (x / y - 1.0).abs() <= 0.01 || disagree_said,
            "{case}: {a} {x} and {b} {y} m/s, no warning: {err}"
        );
    }
    let (e, s) = (speed("eigen"), speed("sampled"));
    assert!(
        (s / e - 1.0).abs() <= 0.01 || says(&v, &err, "sampling:"),
        "{case}: sampled {s} against eigen {e} m/s, no sampling warning: {err}"
    );
}

#[test]
fn controlled_rect_plate() {
    controlled_corpus_case("rect-plate");
}

#[test]
fn controlled_swept_plate() {
    controlled_corpus_case("swept-plate");
}

#[test]
fn controlled_tapered_thick_plate() {
    controlled_corpus_case("tapered-thick-plate");
}

#[test]
fn controlled_delta_plate() {
    controlled_corpus_case("delta-plate");
}

#[test]
fn controlled_thin_plate() {
    controlled_corpus_case("thin-plate");
}

#[test]
fn controlled_orthotropic_swept_plate() {
    controlled_corpus_case("orthotropic-swept-plate");
}

#[test]
fn controlled_point_supported_plate() {
    controlled_corpus_case("point-supported-plate");
}

#[test]
fn controlled_goland_wing() {
    controlled_corpus_case("goland-wing");
}
