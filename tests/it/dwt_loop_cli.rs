//! `dwt loop` and `dwt study points|delay` through the real binary on the paper plate: the frequency-domain
//! DWT flutter speed (continuation and full p-k sweep agree: two solvers of one equation), the placements
//! against the targets on a richer truth, the delay's high-frequency instability, and bad input.

use crate::common;

use serde_json::Value;
use std::process::{Command, Output};

fn dwt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap()
}

fn json_of(args: &[&str]) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let mut a: Vec<&str> = args.to_vec();
    let d = dir.path().to_str().unwrap().to_string();
    a.extend(["--json", "-o", &d]);
    let out = dwt(&a);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn loop_json_has_the_headline_keys_and_both_solvers_agree() {
    let v = json_of(&["loop", "paper-plate", "--points", "4"]);
    for key in [
        "flutter_speed_m_s",
        "flutter_frequency_hz",
        "reference_speed_m_s",
        "error_percent",
        "points",
        "modes",
        "placement",
        "method",
        "actuation",
        "delay_ms",
        "noise_percent",
    ] {
        assert!(!v[key].is_null(), "{key} missing: {v}");
    }
    assert_eq!(v["points"].as_array().unwrap().len(), 4);
    assert_eq!(v["modes"], 4);
    assert_eq!(v["truth_modes"], 10);
    let (pk, cont) = (
        v["pk_speed_m_s"].as_f64().unwrap(),
        v["continuation_speed_m_s"].as_f64().unwrap(),
    );
    assert!((pk / cont - 1.0).abs() < 1e-6, "p-k {pk} vs continuation {cont}");
    let r = v["reference_speed_m_s"].as_f64().unwrap();
    let e = v["error_percent"].as_f64().unwrap();
    assert!((e - 100.0 * (pk / r - 1.0)).abs() < 1e-9);
    // the 10-mode truth's reference is the 6-mode one of `dwt flutter` (259.009 m/s) within 0.1 %
    assert!((r / 259.009 - 1.0).abs() < 1e-3, "{r}");
}

#[test]
fn spillover_placement_meets_the_targets_on_a_richer_truth_and_under_noise() {
    let v = json_of(&[
        "study",
        "points",
        "paper-plate",
        "--seeds",
        "400",
        "--noise-percent",
        "0,10",
    ]);
    assert_eq!(v["richer_truth_modes"], 20);
    assert_eq!(v["figure_shows_paper_table2"], true);
    let rows = v["rows"].as_array().unwrap();
    let row = |placement: &str, j: u64| {
        rows.iter()
            .find(|r| r["placement"] == placement && r["points"] == j)
            .unwrap_or_else(|| panic!("{placement} {j}"))
    };
    let abs10 = |r: &Value| r["noise"][1]["mean_abs_error_percent"].as_f64().unwrap();
    let mut best_rich = f64::INFINITY;
    for j in 2..=5 {
        let (e, s) = (row("efi", j), row("spillover", j));
        println!(
            "j = {j}: EfI {} nominal {:+.3} %, richer {:+.3} %, 10 % mean|e| {:.2} %; spillover {} nominal {:+.3} %, richer {:+.3} %, 10 % mean|e| {:.2} %",
            e["nodes"], e["nominal_error_percent"].as_f64().unwrap(), e["richer_truth_error_percent"].as_f64().unwrap(), abs10(e),
            s["nodes"], s["nominal_error_percent"].as_f64().unwrap(), s["richer_truth_error_percent"].as_f64().unwrap(), abs10(s)
        );
        // beats EfI's mean |error| at 10 % shape noise for every j from 2 to 5
        assert!(
            abs10(s) < abs10(e),
            "j = {j}: spillover {} vs EfI {}",
            abs10(s),
            abs10(e)
        );
        assert!(s["cond_phi_hat"].as_f64().unwrap() <= 10.0);
        best_rich = best_rich.min(s["richer_truth_error_percent"].as_f64().unwrap().abs());
    }
    // under 1 % against the 20-mode truth with at most 5 points, without noise
    assert!(best_rich < 1.0, "{best_rich}");
}

/// The paper's Table 2 markers belong on the paper plate's figure only.
#[test]
fn the_points_figure_of_another_case_has_no_paper_markers() {
    let case = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/corpus/rect-plate.toml");
    let v = json_of(&[
        "study",
        "points",
        case,
        "--seeds",
        "2",
        "--noise-percent",
        "0",
        "--points",
        "3",
    ]);
    assert_eq!(v["figure_shows_paper_table2"], false);
    assert!(v["files"].as_array().unwrap().iter().any(|f| f == "points.png"));
}

/// Fig. 14's sudden jump: up to 2 ms the loop flutters on the flutter branch (below 20 Hz); from 3 ms a
/// branch above 100 Hz (spilled high modes) goes unstable first, at 5 ms at half the reference speed. The
/// p-k sweep on the exact GAFs and the linear loop's eigenvalues (minimum-state aero, Padé delay) see the
/// same branch.
#[test]
fn a_delay_of_a_few_milliseconds_destabilises_a_high_frequency_branch() {
    let v = json_of(&[
        "study",
        "delay",
        "paper-plate",
        "--seeds",
        "2",
        "--noise-percent",
        "0",
        "--delay-ms",
        "0,1,2,3,5",
    ]);
    let sweeps = v["sweeps"].as_array().unwrap();
    let reference = v["reference_speed_m_s"].as_f64().unwrap();
    let freq = |i: usize| sweeps[i]["first_flutter_frequency_hz"].as_f64().unwrap();
    let speed = |i: usize| sweeps[i]["first_flutter_speed_m_s"].as_f64().unwrap();
    for (i, w) in sweeps.iter().enumerate().take(3) {
        assert!(freq(i) < 20.0, "{w}");
    }
    assert!(freq(3) > 100.0 && speed(3) < reference, "{}", sweeps[3]);
    assert!(freq(4) > 100.0 && speed(4) < 0.6 * reference, "{}", sweeps[4]);
    // the continuation follows the flutter branch: at 1 ms it equals the sweep's onset there
    let cont_1ms = v["cells"][1]["mean_speed_m_s"].as_f64().unwrap();
    assert!((cont_1ms / speed(1) - 1.0).abs() < 1e-6);
    // the linear loop's first instability at 3 ms: the same branch
    let r = v["remedies"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["remedy"] == "delay alone" && r["delay_ms"].as_f64() == Some(3.0))
        .unwrap();
    let (fe, ve) = (r["frequency_hz"].as_f64().unwrap(), r["speed_m_s"].as_f64().unwrap());
    assert!(
        (fe / freq(3) - 1.0).abs() < 0.02 && (ve / speed(3) - 1.0).abs() < 0.03,
        "{r} vs {}",
        sweeps[3]
    );
}

#[test]
fn bad_loop_input_gets_one_line() {
    let d = tempfile::tempdir().unwrap();
    let o = d.path().to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut a = vec!["loop", "paper-plate", "-o", o];
        a.extend_from_slice(extra);
        dwt(&a)
    };
    common::assert_one_line_error(&run(&["--points", "500"]), &["points = 500", "99 candidate"]);
    common::assert_one_line_error(&run(&["--nodes", "91,100,4"]), &["points[3] = 4", "constrained"]);
    common::assert_one_line_error(
        &run(&["--nodes", "91,100,99999"]),
        &["points[3] = 99999", "no such node"],
    );
    common::assert_one_line_error(&run(&["--nodes", "91,100,91"]), &["points[3] = 91", "twice"]);
    common::assert_one_line_error(
        &run(&["--points", "3", "--modes", "4"]),
        &["4 target modes need at least 4 points"],
    );
    common::assert_one_line_error(&run(&["--delay-ms=-1"]), &["--delay-ms -1"]);
    common::assert_one_line_error(&run(&["--noise-percent", "150"]), &["--noise-percent 150"]);
}

#[test]
fn the_loop_section_holds_the_defaults_and_flags_win() {
    let v = json_of(&[
        "loop",
        "paper-plate",
        "--set",
        "loop.points=5",
        "--set",
        "loop.delay_ms=1.0",
    ]);
    assert_eq!(v["points"].as_array().unwrap().len(), 5);
    assert_eq!(v["delay_ms"], 1.0);
    let v = json_of(&["loop", "paper-plate", "--set", "loop.points=5", "--points", "3"]);
    assert_eq!(v["points"].as_array().unwrap().len(), 3);
    let d = tempfile::tempdir().unwrap();
    let o = d.path().to_str().unwrap();
    common::assert_one_line_error(
        &dwt(&["loop", "paper-plate", "-o", o, "--set", "loop.max_condition=0.5"]),
        &["loop.max_condition = 0.5", ">= 1"],
    );
    common::assert_one_line_error(
        &dwt(&["check", "paper-plate", "--set", "loop.points=0"]),
        &["loop.points = 0", ">= 1"],
    );
}

/// The three methods through the CLI on the default loop (4 EfI points): the headline keys, the same speed
/// within 0.5 % (eigen: minimum-state aero; time: 10 kHz stepping), and the method named in the output.
#[test]
fn eigen_and_time_methods_agree_with_the_frequency_domain() {
    let f = json_of(&["loop", "paper-plate"]);
    let vf = f["flutter_speed_m_s"].as_f64().unwrap();
    for method in ["eigen", "time"] {
        let v = json_of(&["loop", "paper-plate", "--method", method]);
        assert_eq!(v["method"], method);
        let s = v["flutter_speed_m_s"].as_f64().unwrap();
        assert!((s / vf - 1.0).abs() < 5e-3, "{method}: {s} vs frequency {vf}");
        assert_eq!(v["frequency_domain_speed_m_s"].as_f64().unwrap(), vf);
        assert!(v["loop_states"].as_u64().unwrap() >= 2 * 10 + 4, "{v}");
    }
    // controlled: the H∞ controller's order and γ are reported, the speed moves by less than 0.5 %
    let c = json_of(&["loop", "paper-plate", "--method", "eigen", "--actuation", "controlled"]);
    assert_eq!(c["actuation"], "controlled");
    assert!(c["controller"]["order"].as_u64().unwrap() > 0);
    let sc = c["flutter_speed_m_s"].as_f64().unwrap();
    assert!((sc / vf - 1.0).abs() < 5e-3 && sc != vf, "{sc} vs {vf}");
}

#[test]
fn loop_method_misuse_is_one_clear_line() {
    let cases: [(&[&str], &str); 4] = [
        (
            &["loop", "paper-plate", "--method", "time", "--delay-ms", "0.05"],
            "whole samples",
        ),
        (
            &[
                "loop",
                "paper-plate",
                "--noise-model",
                "sensor",
                "--noise-percent",
                "10",
            ],
            "--method time",
        ),
        (
            &["loop", "paper-plate", "--actuation", "controlled", "--ramp-rate", "2"],
            "--method time",
        ),
        (&["loop", "paper-plate", "--band-limit-hz=-3"], "--band-limit-hz -3"),
    ];
    for (args, want) in cases {
        let out = dwt(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(want), "{args:?}: {err}");
        assert_eq!(common::message_lines(&err), 1, "{args:?}: {err}");
    }
}
