//! The real `dwt` binary: JSON on stdout, one-line errors for malformed cases.

use std::process::Command;

fn dwt(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap()
}

fn case_file(text: &str) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path.display().to_string())
}

const GOOD: &str =
    "[case]\nname = \"t\"\n\n[structure]\nmodal_model = \"paper-plate\"\nn_modes = 4\n\n[[exciters]]\nnode = 92\n";

fn one_line_error(text: &str, needles: &[&str]) {
    let (dir, path) = case_file(text);
    let out = dwt(&["rig", &path, "--json", "-o", dir.path().to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "expected '{n}' in: {err}");
    }
    assert!(out.stdout.is_empty());
}

#[test]
fn rig_json_is_one_object_with_the_rig_size() {
    let dir = tempfile::tempdir().unwrap();
    let out = dwt(&["rig", "paper-plate", "--json", "-o", dir.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["n_modes"], 10);
    assert_eq!(v["n_exciters"], 4);
    assert_eq!(v["n_states"], 24);
    assert!(dir.path().join("force_frf.png").is_file());
}

#[test]
fn set_overrides_reach_the_design() {
    let dir = tempfile::tempdir().unwrap();
    let out = dwt(&[
        "rig",
        "paper-plate",
        "--json",
        "--set",
        "exciters.1.resistance_ohm=1.04",
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Blocked-coil force K_f G_V / R = 7.30 / 1.04.
    let f = v["exciters"][0]["blocked_dc_force_n_per_v"].as_f64().unwrap();
    assert!((f - 7.30 / 1.04).abs() < 1e-12);
}

#[test]
fn malformed_cases_get_one_line_naming_key_value_and_line() {
    one_line_error(
        &GOOD.replace("node = 92", "node = 92\nresistence_ohm = 1"),
        &["case.toml:10:", "resistence_ohm"],
    );
    one_line_error(
        &GOOD.replace("node = 92", "node = 92\nresistance_ohm = -0.5"),
        &["case.toml:10:", "exciters[1].resistance_ohm = -0.5", "must be > 0"],
    );
    one_line_error(
        &GOOD.replace("node = 92", "node = 1000"),
        &["case.toml:9:", "exciters[1].node = 1000", "no such node"],
    );
    one_line_error(&GOOD.replace("[structure]", "[structure"), &["case.toml:4:"]);
    one_line_error(
        &GOOD.replace("n_modes = 4", "n_modes = 40"),
        &["structure.n_modes = 40", "only 12 modes"],
    );
}

#[test]
fn unknown_case_names_the_builtins() {
    let out = dwt(&["rig", "nonesuch"]);
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("paper-plate") && err.contains("experimental-plate"),
        "{err}"
    );
}
