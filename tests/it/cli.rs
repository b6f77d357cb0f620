//! The real `dwt` binary: JSON on stdout, one-line errors for malformed cases.

use crate::common;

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

// ---- issue 10: sizes, checks without a rig, constrained exciters, ranges, messages ----

use std::time::Duration;

/// The kill deadline of the size tests: refusing at case-check time takes milliseconds, while
/// the runs they refuse would allocate hundreds of GB or run for hours.
const QUICK: Duration = Duration::from_secs(60);

/// 4 GiB whatever the machine, so the estimates below exceed it everywhere.
const LIMIT_4_GIB: [(&str, &str); 1] = [("DWT_MEMORY_LIMIT_MB", "4096")];

fn refused(args: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let mut a = args.to_vec();
    a.extend(["-o", dir.path().to_str().unwrap()]);
    let out = common::dwt_within(&a, &LIMIT_4_GIB, QUICK);
    common::assert_one_line_error(&out, needles);
}

#[test]
fn a_sweep_with_a_nanosecond_step_is_refused_with_its_estimate() {
    // (4 s sweep + 12 s tail) / 1e-9 s = 1.6e10 samples of 1 voltage + 4 forces, 8 B each.
    refused(
        &[
            "sweep",
            "--set",
            "rig.internal_step_s=1e-9",
            "--set",
            "demo.communication_step_s=1e-9",
        ],
        &[
            "demo.communication_step_s = 1e-9",
            "6.4e11 bytes",
            "1.6e10 samples x 5 signals",
            "4.0 GiB limit (DWT_MEMORY_LIMIT_MB)",
        ],
    );
}

#[test]
fn a_sweep_of_1e7_s_is_refused_with_its_estimate() {
    // (1e7 + 12) s / 1e-4 s = 1.0e11 samples x 5 signals x 8 B = 4.0e12 B.
    refused(
        &["sweep", "--set", "demo.sweep_duration_s=1e7"],
        &[
            "--set demo.sweep_duration_s=1e7",
            "demo.sweep_duration_s = 1e7",
            "4.0e12 bytes",
        ],
    );
}

#[test]
fn a_sweep_of_more_internal_steps_than_the_cap_is_refused() {
    // 16 s / 1e-8 s = 1.6e9 internal steps (the record, 1.6e5 samples, would fit).
    refused(
        &["sweep", "--set", "rig.internal_step_s=1e-8"],
        &[
            "--set rig.internal_step_s=1e-8",
            "rig.internal_step_s = 1e-8",
            "1.6e9 internal rig steps",
            "cap of 1e8",
        ],
    );
}

#[test]
fn flutter_grids_beyond_the_cap_are_refused() {
    refused(
        &["flutter", "goland-wing", "--set", "flutter.n_velocities=10000000"],
        &["flutter.n_velocities = 10000000", "more than 100000 velocities"],
    );
    refused(
        &["flutter", "goland-wing", "--set", "flutter.k_points=100000000"],
        &["flutter.k_points = 100000000", "more than 100000 reduced frequencies"],
    );
}

#[test]
fn a_flutter_sweep_over_the_memory_limit_is_refused() {
    // goland-wing: (1e5 velocities x (pk + state_space) + 300 k values x k) x 1 Mach x 4 aero
    // modes x ~1 kB = 8.0e8 B > 512 MiB.
    let out = common::dwt_within(
        &["check", "goland-wing", "--set", "flutter.n_velocities=100000"],
        &[("DWT_MEMORY_LIMIT_MB", "512")],
        QUICK,
    );
    common::assert_one_line_error(&out, &["flutter.n_velocities = 100000", "8.0e8 bytes", "0.5 GiB limit"]);
}

#[test]
fn a_2000_x_2000_fe_plate_is_refused_before_meshing() {
    let fe = "[case]\nname = \"big\"\n\n[structure]\nn_modes = 4\n\n[fe]\n\n[[fe.materials]]\nname = \"al\"\nyoungs_modulus_pa = 7e10\npoisson_ratio = 0.3\ndensity_kg_m3 = 2700.0\n\n[[fe.rectangular_plates]]\nlength_x_m = 1.0\nwidth_y_m = 1.0\nthickness_m = 0.01\nmaterial = \"al\"\nelements_x = 2000\nelements_y = 2000\n\n[[fe.constraints]]\ny_m = 0.0\ncomponents = \"123456\"\n";
    let (_dir, path) = case_file(fe);
    // 4e6 quads x 2 x 24² x 8 B + 2 x 324 x 2001² x 16 B + 6 x 2001² x 2 x 4 modes x 8 B = 8.0e10 B
    refused(
        &["modes", &path],
        &[
            "case.toml:",
            "fe.rectangular_plates[1].elements_x = 2000",
            "8.0e10 bytes",
            "4.0e6 nodes",
        ],
    );
}

#[test]
fn too_many_fe_modes_are_blamed_on_the_mode_count() {
    let fe = "[case]\nname = \"t\"\n\n[structure]\nn_modes = 5000\n\n[fe]\n\n[[fe.materials]]\nname = \"al\"\nyoungs_modulus_pa = 7e10\npoisson_ratio = 0.3\ndensity_kg_m3 = 2700.0\n\n[[fe.rectangular_plates]]\nlength_x_m = 1.0\nwidth_y_m = 1.0\nthickness_m = 0.01\nmaterial = \"al\"\nelements_x = 300\nelements_y = 300\n\n[[fe.constraints]]\ny_m = 0.0\ncomponents = \"123456\"\n";
    let (_dir, path) = case_file(fe);
    // Lanczos vectors: 6 x 301² DOFs x 2 x 5000 modes x 8 B = 4.3e10 B, most of the estimate.
    refused(
        &["modes", &path],
        &["case.toml:5", "structure.n_modes = 5000", "4.3e10 B of Lanczos vectors"],
    );
}

#[test]
fn the_memory_limit_variable_is_honoured() {
    // The default sweep stores 1.6e5 samples x 5 signals x 8 B = 6.4e6 B: over 1 MiB.
    let out = common::dwt_within(&["check"], &[("DWT_MEMORY_LIMIT_MB", "1")], QUICK);
    common::assert_one_line_error(&out, &["6.4e6 bytes", "1.6e5 samples", "DWT_MEMORY_LIMIT_MB"]);
    let out = common::dwt_within(&["check"], &[("DWT_MEMORY_LIMIT_MB", "8")], QUICK);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn check_passes_on_every_builtin_case() {
    let out = dwt(&["cases", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: Vec<String> = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap().to_string())
        .collect();
    assert!(names.iter().any(|n| n == "goland-wing"), "{names:?}");
    for n in &names {
        let out = common::dwt_within(&["check", n, "--json"], &[], QUICK);
        assert!(
            out.status.success(),
            "dwt check {n}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let toml_exciters = v["case"]["exciters"].as_array().map(|a| a.len()).unwrap_or(0);
        assert_eq!(v["n_exciters"].as_u64(), Some(toml_exciters as u64), "{n}");
    }
}

#[test]
fn an_exciter_on_a_clamped_fe_node_is_refused() {
    // experimental-plate: node 1 lies on y = 0, clamped in all six components by fe.constraints[1].
    let out = dwt(&["check", "experimental-plate", "--set", "exciters.1.node=1"]);
    common::assert_one_line_error(
        &out,
        &[
            "--set exciters.1.node=1",
            "exciters[1].node = 1",
            "fully clamped by fe.constraints[1]",
            "tz is a constrained DOF",
        ],
    );
    // a partial constraint: tz held on the free edge's corner node 54, and the exciter pushes in tz
    let text = dwt::case::builtin::case("experimental-plate")
        .unwrap()
        .text
        .replace("node = 48", "node = 54")
        .replace(
            "[[fe.constraints]]\ny_m = 0.0",
            "[[fe.constraints]]\nnodes = [54]\ncomponents = \"3\"\n\n[[fe.constraints]]\ny_m = 0.0",
        );
    let (dir, path) = case_file(&text);
    let out = dwt(&["rig", &path, "-o", dir.path().to_str().unwrap()]);
    common::assert_one_line_error(
        &out,
        &[
            "exciters[2].node = 54",
            "constrained by fe.constraints[1] (tz)",
            "constrained DOF",
        ],
    );
}

#[test]
fn an_exciter_where_every_mode_shape_is_zero_is_refused() {
    // The built-in paper-plate modal data hold the clamped root (node 1) fixed: all shapes 0 there.
    let (dir, path) = case_file(&GOOD.replace("node = 92", "node = 1"));
    let out = dwt(&["rig", &path, "-o", dir.path().to_str().unwrap()]);
    common::assert_one_line_error(
        &out,
        &[
            "case.toml:9",
            "exciters[1].node = 1",
            "mode shapes of 'paper-plate' is zero at node 1 in tz",
        ],
    );
}

#[test]
fn values_outside_physical_ranges_warn_and_name_the_range() {
    let out = dwt(&["check", "--json", "--set", "exciter_defaults.resistance_ohm=1e-300"]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let warning = err
        .lines()
        .find(|l| l.starts_with("dwt: warning:"))
        .expect("a warning line");
    for n in [
        "exciter_defaults.resistance_ohm = 1e-300",
        "outside 1e-3..1e3 Ohm",
        "coil resistance",
    ] {
        assert!(warning.contains(n), "{n} in {warning}");
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["warnings"].as_array().unwrap().len(), 1, "{v}");
    // Table 1 values and the shipped cases are in range: no warnings.
    for case in ["paper-plate", "experimental-plate", "goland-wing"] {
        let out = dwt(&["check", case]);
        assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"), "{case}");
    }
}

#[test]
fn case_paths_that_are_not_files_say_what_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    common::assert_one_line_error(&dwt(&["check", d]), &[d, "is a directory, not a case file"]);
    common::assert_one_line_error(&dwt(&["check", "/dev/null"]), &["/dev/null is a device"]);
    let missing = format!("{d}/missing.toml");
    let out = dwt(&["check", &missing]);
    common::assert_one_line_error(&out, &["cannot read case file", &missing, "No such file"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
}

#[test]
fn operating_system_errors_print_once() {
    let out = dwt(&[
        "modes",
        "experimental-plate",
        "--no-plots",
        "--export-matrices",
        "/dev/null/x",
    ]);
    common::assert_one_line_error(&out, &["/dev/null/x", "Not a directory"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("Not a directory").count(), 1, "{err}");
}

#[test]
fn flag_and_override_errors_blame_the_flag_not_the_builtin_file() {
    for case in ["goland-wing", "experimental-plate"] {
        let out = dwt(&["modes", case, "--n-modes", "0", "--no-plots"]);
        common::assert_one_line_error(&out, &["--n-modes 0", "structure.n_modes = 0"]);
        assert!(!String::from_utf8_lossy(&out.stderr).contains("builtin:"));
    }
    let out = dwt(&["check", "experimental-plate", "--set", "structure.n_modes=100000"]);
    common::assert_one_line_error(&out, &["--set structure.n_modes=100000", "structure.n_modes = 100000"]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("builtin:"));
}

#[test]
fn modal_file_errors_count_entries_from_one() {
    let mut m: serde_json::Value =
        serde_json::from_str(dwt::case::builtin::modal_model("paper-plate").unwrap().text).unwrap();
    // the first mode (entry 1, as --set counts) gets a negative frequency
    m["modes"][0]["frequency_hz"] = (-1.0).into();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.modal.json"), m.to_string()).unwrap();
    let case = dir.path().join("case.toml");
    std::fs::write(&case, GOOD.replace("\"paper-plate\"", "\"m.modal.json\"")).unwrap();
    let out = dwt(&["check", case.to_str().unwrap()]);
    common::assert_one_line_error(&out, &["modes[1].frequency_hz = -1", "must be finite and >= 0"]);
}

#[test]
fn a_partial_override_of_a_missing_section_starts_from_its_defaults() {
    // goland-wing has no [control]: W_P is the paper's with the band replaced.
    let out = dwt(&["check", "goland-wing", "--json", "--set", "control.w_p.band_hz=[4,18]"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let w_p = &v["case"]["control"]["w_p"];
    let paper = serde_json::to_value(dwt::control::weights::WeightSpec::paper_performance()).unwrap();
    assert_eq!(w_p["kind"], paper["kind"], "{w_p}");
    assert_eq!(w_p["order"], paper["order"], "{w_p}");
    assert_eq!(w_p["band_hz"], serde_json::json!([4.0, 18.0]));
    // a section with required fields cannot be made by --set: say which and what to do
    let bare = common::case_without("experimental-plate", "flutter");
    let out = dwt(&[
        "check",
        bare.path().to_str().unwrap(),
        "--set",
        "flutter.n_velocities=10",
    ]);
    common::assert_one_line_error(
        &out,
        &[
            "--set flutter.n_velocities=10",
            "velocity_range_m_s",
            "no [flutter] section",
        ],
    );
}

#[test]
fn a_closed_stdout_ends_quietly() {
    // `dwt flutter ... --json | head -c 0`: the reader is gone before the JSON is printed
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_dwt"))
        .args([
            "flutter",
            "paper-plate",
            "--json",
            "--no-plots",
            "-o",
            dir.path().to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked") && !err.contains("backtrace"), "{err}");
    assert!(out.status.success(), "{:?}: {err}", out.status);
}

/// The one warning line `dwt check` prints for an override (issue 22: these passed silently).
fn check_warning(set: &str) -> String {
    let out = dwt(&["check", "paper-plate", "--set", set]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("dwt: warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    warnings[0].to_string()
}

#[test]
fn a_10_m_plate_and_an_aluminium_of_1225_kg_m3_warn() {
    let w = check_warning("fe.trapezoid_plates.1.span_m=10");
    assert!(
        w.contains("fe.trapezoid_plates[1].span_m = 10") && w.contains("outside 1e-2..5e0 m"),
        "{w}"
    );
    // Aluminium alloys are 2.6-2.9 t/m³; 1225 is the air's 1.225 typed in the wrong unit.
    let w = check_warning("fe.materials.1.density_kg_m3=1225");
    assert!(w.contains("density_kg_m3 = 1225") && w.contains("\"aluminium\""), "{w}");
    // An unnamed material keeps the wide solid range: 1225 kg/m³ (a polymer) is fine there.
    let out = dwt(&[
        "check",
        "paper-plate",
        "--set",
        "fe.materials.1.name=polymer",
        "--set",
        "fe.materials.1.density_kg_m3=1225",
    ]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
}

#[test]
fn check_refuses_loop_nodes_the_loop_would_refuse() {
    let out = dwt(&["check", "paper-plate", "--set", "loop.nodes=[92,5000]"]);
    common::assert_one_line_error(&out, &["loop.nodes[2] = 5000", "no such node"]);
    // node 4 is the clamped support mount: tz does not move there
    let out = dwt(&["check", "paper-plate", "--set", "loop.nodes=[4,92]"]);
    common::assert_one_line_error(&out, &["loop.nodes[1] = 4", "does not move out of plane"]);
}

#[test]
fn a_1000_m_plate_is_not_blamed_on_rust_debug_text() {
    let out = dwt(&["check", "paper-plate", "--set", "fe.trapezoid_plates.1.span_m=1000"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("span_m = 1000") && err.contains("check dimensions and units"),
        "{err}"
    );
    assert!(
        !err.contains("fe.constraints = :") && !err.contains("Err(") && !err.contains("{ "),
        "{err}"
    );
}

#[test]
fn noisy_speeds_do_not_depend_on_the_order_of_the_nodes() {
    // issue 19: the same seed gave 250.44 and 251.62 m/s for these two listings of one set
    let (a, b) = (noisy_speed("91,100,21", "3"), noisy_speed("21,91,100", "3"));
    assert!((a - b).abs() <= 1e-9 * a, "{a} vs {b}");
    // and the noise does act: another seed moves it
    assert!((a - noisy_speed("91,100,21", "4")).abs() > 1e-6 * a);
}

/// `dwt loop paper-plate` at 10 % shape noise on these nodes with this seed: the DWT flutter speed.
fn noisy_speed(nodes: &str, seed: &str) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    let out = dwt(&[
        "loop",
        "paper-plate",
        "--nodes",
        nodes,
        "--noise-percent",
        "10",
        "--seed",
        seed,
        "--json",
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["flutter_speed_m_s"].as_f64().unwrap_or_else(|| panic!("{v}"))
}
