//! `dwt controller` and `dwt study` through the real binary: the JSON summary, the plots, and
//! one-line errors for bad weights, a singular problem, a γ search that cannot bracket and an
//! unstable sampled loop.

use crate::common;

use std::process::Command;

fn dwt(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap()
}

const BASE: &str = "[case]\nname = \"t\"\n\n[structure]\nmodal_model = \"paper-plate\"\nn_modes = 4\n\n[[exciters]]\nnode = 92\n\n[[exciters]]\nnode = 99\n";

fn case_with(extra: &str) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, format!("{BASE}{extra}")).unwrap();
    (dir, path.display().to_string())
}

use common::assert_one_line_error as one_line_error;

#[test]
fn controller_json_reports_gamma_norm_order_and_writes_plots() {
    let dir = tempfile::tempdir().unwrap();
    let dump = dir.path().join("design.json");
    let out = dwt(&[
        "controller",
        "paper-plate",
        "--json",
        "-o",
        dir.path().to_str().unwrap(),
        "--dump",
        dump.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let gamma = v["gamma"].as_f64().unwrap();
    let norm = v["hinf_norm"].as_f64().unwrap();
    let lower = v["gamma_lower_bound"].as_f64().unwrap();
    let sampled = v["sampled_hinf_norm"].as_f64().unwrap();
    // The provable bound is below what is achieved, which is below the accepted γ; the optimum is
    // within 0.1 % of the bound and the sampled loop within 5 % of the continuous one.
    assert!(lower > 0.0 && lower <= norm && norm <= gamma * (1.0 + 1e-6), "{v}");
    assert!(v["optimal_hinf_norm"].as_f64().unwrap() <= lower * 1.001, "{v}");
    assert!(sampled <= 1.05 * norm && sampled >= 0.95 * norm, "{v}");
    assert_eq!(v["order"], 56);
    assert_eq!(v["augmented_states"], 56);
    assert_eq!(v["closed_loop_stable"], true);
    assert_eq!(v["discrete_loop_stable"], true);
    for f in [
        "sensitivity.png",
        "control_sensitivity.png",
        "complementary_sensitivity.png",
        "controller.json",
    ] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dump).unwrap()).unwrap();
    assert!(d["controller"]["a"].is_array() && d["discrete"]["ss"]["a"].is_array());
}

#[test]
fn unstable_weight_names_the_key_and_line() {
    let (dir, path) = case_with("\n[control.w_p]\nkind = \"transfer_function\"\nnum = [1.0]\nden = [1.0, -2.0]\n");
    let out = dwt(&["controller", &path, "-o", dir.path().to_str().unwrap()]);
    one_line_error(&out, &["control.w_p.den", "unstable", ":17:"]);
}

#[test]
fn weight_pole_on_the_imaginary_axis_is_rejected() {
    let (dir, path) = case_with("\n[control.w_p]\nkind = \"transfer_function\"\nnum = [10.0]\nden = [1.0, 0.0]\n");
    let out = dwt(&["controller", &path, "-o", dir.path().to_str().unwrap()]);
    one_line_error(&out, &["control.w_p.den", "imaginary axis"]);
}

#[test]
fn strictly_proper_control_weight_fails_assumption_a2() {
    let (dir, path) = case_with("\n[control.w_u]\nkind = \"transfer_function\"\nnum = [5.0]\nden = [1.0, 100.0]\n");
    let out = dwt(&["controller", &path, "-o", dir.path().to_str().unwrap()]);
    one_line_error(&out, &["assumption A2", "D12", "W_U"]);
}

#[test]
fn gamma_search_that_cannot_bracket_says_so() {
    let (dir, path) = case_with("");
    let out = dwt(&[
        "controller",
        &path,
        "--set",
        "control.gamma_max=0.01",
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    one_line_error(&out, &["cannot bracket", "gamma_max"]);
}

/// ZOH at 1 ms leaves the 2-exciter loop unstable even with γ backed off: an error naming the
/// discretisation, the spectral radius and what to change (it used to exit 0).
#[test]
fn unstable_sampled_loop_is_an_error() {
    let (dir, path) = case_with("\n[control]\ndiscretisation = \"zoh\"\nsample_time_s = 1.0e-3\n");
    let out = dwt(&["controller", &path, "-o", dir.path().to_str().unwrap()]);
    one_line_error(
        &out,
        &[
            "sampled loop is unstable",
            "discretisation = \"zoh\"",
            "spectral radius",
            "tustin",
            "sample_time_s",
        ],
    );
}

#[test]
fn weight_field_that_does_not_belong_to_its_kind_is_an_error() {
    let (dir, path) = case_with("\n[control.w_u]\nkind = \"constant\"\ngain = 0.05\nband_hz = [1.0, 2.0]\n");
    let out = dwt(&["controller", &path, "-o", dir.path().to_str().unwrap()]);
    one_line_error(&out, &["control.w_u.band_hz", "does not apply"]);
}

#[test]
fn sensitivity_study_json_ranks_the_electrical_parameters_first() {
    let (dir, path) = case_with("\n[study.sensitivity]\nduration_s = 1.0\n");
    let out = dwt(&[
        "study",
        "sensitivity",
        &path,
        "--json",
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let top: Vec<&str> = v["ranking"].as_array().unwrap()[..2]
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert!(top.contains(&"K_f") && top.contains(&"R"), "{v}");
}

/// `control.centre_on_flutter` centres W_P's band (ratio kept) on the frequency `dwt flutter`
/// reports, and the Tustin prewarp follows it.
#[test]
fn w_p_band_can_be_centred_on_the_flutter_frequency() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().to_str().unwrap();
    let run = |args: &[&str]| -> serde_json::Value {
        let out = dwt(args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let fl = run(&["flutter", "paper-plate", "--json", "--no-plots", "-o", o]);
    let f = fl["flutter_frequency_hz"].as_f64().unwrap();
    let c = run(&[
        "controller",
        "paper-plate",
        "--json",
        "-o",
        o,
        "--set",
        "control.centre_on_flutter=true",
    ]);
    assert_eq!(c["w_p_centre_hz"].as_f64(), Some(f));
    let band: Vec<f64> = c["w_p_band_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!((band[1] / band[0] - 4.0).abs() < 1e-12 && ((band[0] * band[1]).sqrt() - f).abs() < 1e-9);
    assert!((c["prewarp_hz"].as_f64().unwrap() - f).abs() < 1e-9);
    assert_eq!(c["closed_loop_stable"], true);
    // no [flutter] to take it from, or two centres
    let bare = common::case_without("experimental-plate", "flutter");
    one_line_error(
        &dwt(&[
            "controller",
            bare.path().to_str().unwrap(),
            "-o",
            o,
            "--set",
            "control.centre_on_flutter=true",
        ]),
        &["control.centre_on_flutter", "[flutter]"],
    );
    one_line_error(
        &dwt(&[
            "controller",
            "paper-plate",
            "-o",
            o,
            "--set",
            "control.centre_on_flutter=true",
            "--set",
            "control.w_p.centre_hz=12.0",
        ]),
        &["control.centre_on_flutter", "centre_hz"],
    );
}
