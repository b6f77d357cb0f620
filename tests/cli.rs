//! The real `dwt` binary: JSON on stdout, one-line errors for malformed cases.

mod common;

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
    common::assert_one_line_error(&out, needles);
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

#[test]
fn modes_json_prints_frequencies_and_writes_plots_and_matrices() {
    let dir = tempfile::tempdir().unwrap();
    let mtx = dir.path().join("mtx");
    let out = dwt(&[
        "modes",
        "paper-plate",
        "--json",
        "-o",
        dir.path().to_str().unwrap(),
        "--export-matrices",
        mtx.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f: Vec<f64> = v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(f.len(), 10);
    // Paper plate, 33 mm: first bending and first torsion inside the 5-20 Hz band.
    assert!(f[0] > 5.0 && f[1] < 20.0, "{f:?}");
    assert!(dir.path().join("mode_01.png").is_file() && dir.path().join("shapes.csv").is_file());
    for file in ["K.mtx", "M.mtx", "dofs.csv"] {
        assert!(mtx.join(file).is_file(), "{file}");
    }
    let k = std::fs::read_to_string(mtx.join("K.mtx")).unwrap();
    assert!(k.starts_with("%%MatrixMarket matrix coordinate real symmetric"));
}

#[test]
fn fe_case_errors_name_the_key() {
    let fe = "[case]\nname = \"t\"\n\n[structure]\nn_modes = 4\n\n[fe]\n\n[[fe.materials]]\nname = \"al\"\nyoungs_modulus_pa = 7e10\npoisson_ratio = 0.3\ndensity_kg_m3 = 2700.0\n\n[[fe.rectangular_plates]]\nlength_x_m = 1.0\nwidth_y_m = 1.0\nthickness_m = 0.01\nmaterial = \"al\"\nelements_x = 4\nelements_y = 4\n\n[[fe.constraints]]\ny_m = 0.0\ncomponents = \"123456\"\n\n[[exciters]]\nnode = 25\n";
    let (dir, path) = case_file(fe);
    let out = dwt(&["rig", &path, "--json", "-o", dir.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    one_line_error(
        &fe.replace("thickness_m = 0.01", "thickness_m = -0.01"),
        &[
            "case.toml:",
            "fe.rectangular_plates[1].thickness_m = -0.01",
            "must be finite and > 0",
        ],
    );
    one_line_error(
        &fe.replace("y_m = 0.0\ncomponents", "nodes = [999]\ncomponents"),
        &["fe.constraints[1].nodes = 999", "no node has this id"],
    );
    one_line_error(
        &fe.replace("[[fe.constraints]]\ny_m = 0.0\ncomponents = \"123456\"\n", ""),
        &["stiffness matrix is singular", "rigid_body_modes"],
    );
    one_line_error(
        &fe.replace("[structure]\n", "[structure]\nmodal_model = \"paper-plate\"\n"),
        &["structure.modal_model", "not both"],
    );
    one_line_error(
        &GOOD.replace("modal_model = \"paper-plate\"\n", ""),
        &["structure", "give structure.modal_model"],
    );
}
