//! `dwt aero` and `dwt aero-coefficients` through the real binary: one JSON object on stdout,
//! files written, one-line errors naming key and value for bad aero input.

use crate::common;

use std::process::Command;

fn dwt(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap()
}

const CASE: &str = r#"[case]
name = "t"

[structure]
modal_model = "MODAL"
n_modes = 3

[[exciters]]
node = 1

[aero]
reference_chord_m = 1.0
mach = [0.5]
reduced_frequencies = [0.0, 0.1, 0.2, 0.4, 0.6]

[[aero.surfaces]]
root_chord_m = 1.0
tip_chord_m = 1.0
span_m = 2.0
n_chord = 4
n_span = 6

[aero.rfa]
n_lags = 2
"#;

/// A plate modal model 1 x 2 m with 3 x 3 nodes and three made-up smooth modes.
fn modal_json(coincident: bool) -> String {
    let mut nodes = Vec::new();
    let mut id = 1;
    for j in 0..3 {
        for i in 0..3 {
            let (mut x, y) = (i as f64 * 0.5, j as f64 * 1.0);
            if coincident && id == 2 {
                x = 0.0; // on top of node 1
            }
            nodes.push(format!(r#"{{"id": {id}, "x_m": {x}, "y_m": {y}, "z_m": 0.0}}"#));
            id += 1;
        }
    }
    let shape = |f: &dyn Fn(f64, f64) -> f64| {
        let mut rows = Vec::new();
        for j in 0..3 {
            for i in 0..3 {
                rows.push(format!("[{}]", f(i as f64 * 0.5, j as f64)));
            }
        }
        rows.join(", ")
    };
    let modes = [
        (2.0, shape(&|_x, y| (y / 2.0).powi(2))),
        (6.0, shape(&|x, y| (x - 0.4) * y / 2.0)),
        (9.0, shape(&|_x, y| (y / 2.0).powi(3) - 0.5 * (y / 2.0).powi(2))),
    ];
    let modes: Vec<String> = modes
        .iter()
        .map(|(f, s)| {
            format!(r#"{{"frequency_hz": {f}, "damping_ratio": 0.02, "modal_mass_kg": 1.0, "shape": [{s}]}}"#)
        })
        .collect();
    format!(
        r#"{{"format": "dwt-modal-model/1", "name": "m", "nodes": [{}], "components": ["tz"], "modes": [{}]}}"#,
        nodes.join(", "),
        modes.join(", ")
    )
}

fn case_dir(coincident: bool, edit: impl Fn(&str) -> String) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.json"), modal_json(coincident)).unwrap();
    let text = edit(&CASE.replace("MODAL", "m.json"));
    let path = dir.path().join("case.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path.display().to_string())
}

#[test]
fn aero_json_reports_k_list_q_size_and_fit_errors() {
    let (dir, path) = case_dir(false, |s| s.to_string());
    let out_dir = dir.path().join("out");
    let out = dwt(&["aero", &path, "--json", "-o", out_dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["k"], serde_json::json!([0.0, 0.1, 0.2, 0.4, 0.6]));
    assert_eq!(v["q_size"], serde_json::json!([3, 3]));
    assert_eq!(v["n_boxes"], 24);
    let f = &v["fits"][0];
    assert!(f["minimum_state"]["max_rel_error"].as_f64().unwrap() < 0.05, "{f}");
    assert!(f["roger"]["max_rel_error"].as_f64().is_some());
    assert!(out_dir.join("gaf.json").is_file() && out_dir.join("rfa.json").is_file());
    let gaf: dwt::aero::GafSet =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("gaf.json")).unwrap()).unwrap();
    assert_eq!(gaf.q[0].len(), 5);
    let rfa: dwt::aero::rfa::RfaSet =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("rfa.json")).unwrap()).unwrap();
    assert_eq!(rfa.fits[0].minimum_state.lags.len(), 2);
}

#[test]
fn strip_theory_runs_behind_the_same_command() {
    // at M 0.5 strip theory (incompressible) is refused, naming the key
    let (dir, path) = case_dir(false, |s| s.replace("[aero]\n", "[aero]\nmethod = \"strip\"\n"));
    let out = dwt(&["aero", &path, "-o", dir.path().to_str().unwrap()]);
    common::assert_one_line_error(&out, &["aero.mach", "0.5", "incompressible"]);
    let (dir, path) = case_dir(false, |s| {
        s.replace("[aero]\n", "[aero]\nmethod = \"strip\"\n")
            .replace("mach = [0.5]", "mach = [0.0]")
    });
    let out = dwt(&["aero", &path, "--json", "-o", dir.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["method"], "strip-theodorsen");
    assert_eq!(v["q_size"], serde_json::json!([3, 3]));
}

#[test]
fn paper_plate_aero_runs_from_the_builtin_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = dwt(&["aero", "paper-plate", "--json", "-o", dir.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["q_size"], serde_json::json!([6, 6]));
    assert_eq!(v["mach"], serde_json::json!([0.8]));
    assert!(v["fits"][0]["minimum_state"]["max_rel_error"].as_f64().unwrap() < 0.02);
}

#[test]
fn aero_coefficients_prints_cl_cm_and_boxes() {
    let (_dir, path) = case_dir(false, |s| s.to_string());
    let out = dwt(&["aero-coefficients", &path, "--boxes", "--x-ref", "0.25"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["corners"].as_array().unwrap().len(), 24);
    assert_eq!(v["coefficients"].as_array().unwrap().len(), 5);
    assert!(v["coefficients"][0]["cl_pitch"][0].as_f64().unwrap() > 2.0);
}

fn one_line_error(coincident: bool, edit: impl Fn(&str) -> String, needles: &[&str]) {
    let (dir, path) = case_dir(coincident, edit);
    let out = dwt(&["aero", &path, "--json", "-o", dir.path().to_str().unwrap()]);
    common::assert_one_line_error(&out, needles);
}

#[test]
fn bad_aero_input_gets_a_clear_error() {
    one_line_error(
        false,
        |s| s.replace("mach = [0.5]", "mach = [1.0]"),
        &["case.toml:13:", "aero.mach[1] = 1", "subsonic"],
    );
    one_line_error(
        false,
        |s| s.replace("[0.0, 0.1, 0.2, 0.4, 0.6]", "[0.0, -0.1, 0.2]"),
        &["aero.reduced_frequencies[2] = -0.1", ">= 0"],
    );
    one_line_error(
        false,
        |s| s.replace("span_m = 2.0", "span_m = 0.0"),
        &["case.toml:", "aero.surfaces[1].span_m = 0", "zero area"],
    );
    one_line_error(
        false,
        |s| {
            s.replace("tip_chord_m = 1.0", "tip_chord_m = 0.0")
                .replace("root_chord_m = 1.0", "root_chord_m = 0.0")
        },
        &["aero.surfaces[1].root_chord_m = 0", "zero area"],
    );
    one_line_error(
        true,
        |s| s.to_string(),
        &["aero.surfaces[1].spline_nodes = nodes 1 and 2", "coincident"],
    );
    one_line_error(
        false,
        |s| s.replace("n_span = 6", "n_span = 6\nspline_nodes = [1, 2, 77]"),
        &["aero.surfaces[1].spline_nodes[3] = 77", "no such node"],
    );
    one_line_error(
        false,
        |s| s.replace("reduced_frequencies = [0.0, 0.1", "reduced_frequencies = [0.05, 0.1"),
        &["aero.reduced_frequencies[1] = 0.05", "start at 0"],
    );
    one_line_error(false, |s| s.replace("n_lags = 2", "n_lags = 2\nbogus = 1"), &["bogus"]);
}
