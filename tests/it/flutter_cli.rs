//! `dwt flutter` through the real binary on the paper plate: the three methods agree, the
//! mechanism is bending-torsion, several Mach numbers and the ISA matched point run, and bad
//! input gets one line naming the key and the value (or a warning saying what to change).

use crate::common;

use serde_json::Value;
use std::process::{Command, Output};

fn dwt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap()
}

fn flutter_json(extra: &[&str]) -> (Value, String, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap().to_string();
    let mut args = vec!["flutter", "paper-plate", "--json", "--no-plots", "-o", &d];
    args.extend_from_slice(extra);
    let out = dwt(&args);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{err}");
    (serde_json::from_slice(&out.stdout).unwrap(), err, dir)
}

fn speed(r: &Value) -> f64 {
    r["flutter_speed_m_s"]
        .as_f64()
        .unwrap_or_else(|| panic!("no flutter: {}", r["summary"]))
}

#[test]
fn paper_plate_methods_agree_and_flutter_is_bending_torsion() {
    let (v, _, dir) = flutter_json(&[]);
    let results = v["results"].as_array().unwrap();
    let by = |m: &str| results.iter().find(|r| r["method"] == m).unwrap();
    let (pk, k, ss) = (speed(by("pk")), speed(by("k")), speed(by("state_space")));
    println!("paper plate M 0.8: p-k {pk:.3}, k {k:.3}, state space {ss:.3} m/s");
    // p-k and k solve the same harmonic equation at g = 0 from the same spline of Q(k): equal
    assert!((pk / k - 1.0).abs() < 1e-6, "p-k {pk} vs k {k}");
    // the state space sees the minimum-state fit of Q (about 1 % error): within 0.5 %
    assert!((ss / pk - 1.0).abs() < 0.005, "state space {ss} vs p-k {pk}");
    let spread = v["agreement"][0]["max_relative_spread"].as_f64().unwrap();
    assert!(spread < 0.005 && (spread - (ss / pk - 1.0).abs()).abs() < 1e-9);
    // headline = first method; the density is chosen to put it at the paper's 259 m/s
    assert_eq!(v["method"], "pk");
    assert!((speed(&v) - 259.0).abs() < 1.0, "{}", speed(&v));
    let f = v["flutter_frequency_hz"].as_f64().unwrap();
    let fr = v["vacuum_frequencies_hz"].as_array().unwrap();
    let (f1, f2) = (fr[0].as_f64().unwrap(), fr[1].as_f64().unwrap());
    assert!(
        f > f1 && f < f2,
        "flutter frequency {f} between bending {f1} and torsion {f2}"
    );
    let kf = v["flutter_reduced_frequency"].as_f64().unwrap();
    assert!((kf - 2.0 * std::f64::consts::PI * f * 0.9525 / speed(&v)).abs() < 1e-9);
    // mechanism: the torsion branch meets the bending one; both modes in the flutter eigenvector
    let m = &v["mechanism"];
    assert_eq!(m["flutter_branch_mode"], 2);
    assert_eq!(m["nearest_branch_mode"], 1);
    let share: Vec<u64> = m["participation"].as_array().unwrap()[..2]
        .iter()
        .map(|p| p["mode"].as_u64().unwrap())
        .collect();
    assert!(share.contains(&1) && share.contains(&2), "{m}");
    // tables and files
    let t = &by("pk")["tables"][1];
    assert_eq!(t["velocity_m_s"].as_array().unwrap().len(), 200);
    for f in [
        "flutter.json",
        "structure.json",
        "gaf.json",
        "vg_pk_M0.8.csv",
        "vg_k_M0.8.csv",
        "vg_state_space_M0.8.csv",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.path().join("vg_pk_M0.8.csv")).unwrap();
    assert!(csv.starts_with("mode,velocity_m_s,damping_g,frequency_hz"));
    assert_eq!(csv.lines().count(), 1 + 6 * 200);
}

#[test]
fn several_mach_numbers_in_one_run() {
    let (v, _, _d) = flutter_json(&["--set", "aero.mach=[0.5, 0.8]", "--method", "pk"]);
    let r = v["results"].as_array().unwrap();
    assert_eq!(r.len(), 2);
    let (v5, v8) = (speed(&r[0]), speed(&r[1]));
    println!("p-k flutter: M 0.5 {v5:.2} m/s, M 0.8 {v8:.2} m/s");
    assert_eq!((r[0]["mach"].as_f64(), r[1]["mach"].as_f64()), (Some(0.5), Some(0.8)));
    // compressibility raises the aerodynamic forces: the flutter speed falls with Mach
    assert!(v8 < v5, "M 0.8 {v8} should flutter below M 0.5 {v5}");
}

#[test]
fn matched_point_takes_isa_density_and_reports_no_flutter_in_its_range() {
    let text = dwt::case::builtin::case("paper-plate").unwrap().text;
    let text = text.replace(
        "density_kg_m3 = 3.9\nvelocity_range_m_s = [100.0, 500.0]",
        "atmosphere = \"matched\"\nvelocity_range_m_s = [240.0, 270.0]",
    );
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("matched.toml");
    std::fs::write(&case, text).unwrap();
    let d = dir.path().to_str().unwrap();
    let out = dwt(&[
        "flutter",
        case.to_str().unwrap(),
        "--json",
        "--no-plots",
        "-o",
        d,
        "--method",
        "pk",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    // at ISA density (0.42-0.73 kg/m³ here) the plate flutters near 545 m/s, far above Mach 0.8
    assert!(v["flutter_speed_m_s"].is_null());
    assert!(v["no_flutter"].as_str().unwrap().contains("no flutter in [240, 270]"));
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("flutter.json")).unwrap()).unwrap();
    let p = &report["results"][0]["branches"][0]["points"];
    for i in [0, 100, 199] {
        let vel = p[i]["velocity_m_s"].as_f64().unwrap();
        let rho = p[i]["density_kg_m3"].as_f64().unwrap();
        let alt = dwt::flutter::atmosphere::isa_altitude_for_speed_of_sound(vel / 0.8);
        assert!((rho - dwt::flutter::atmosphere::isa_density_kg_m3(alt)).abs() < 1e-12);
    }
    // 240 m/s at M 0.8 is a = 300 m/s, T = 224 K, about 9.9 km: ρ ≈ 0.42 (ISA 10 km: 0.4135)
    let rho0 = p[0]["density_kg_m3"].as_f64().unwrap();
    assert!((0.41..0.43).contains(&rho0), "{rho0}");
}

#[test]
fn bad_flutter_input_names_key_and_value() {
    let d = tempfile::tempdir().unwrap();
    let o = d.path().to_str().unwrap();
    for (set, needles) in [
        (
            "flutter.velocity_range_m_s=[300.0, 100.0]",
            vec!["flutter.velocity_range_m_s", "[300, 100]", "empty"],
        ),
        ("flutter.density_kg_m3=-1.0", vec!["flutter.density_kg_m3", "-1", "> 0"]),
        ("flutter.density_kg_m3=0.0", vec!["flutter.density_kg_m3", "= 0", "> 0"]),
        ("flutter.n_velocities=1", vec!["flutter.n_velocities", "1", ">= 2"]),
        ("flutter.mach=[0.7]", vec!["flutter.mach[1]", "0.7", "aero.mach"]),
        ("flutter.methods=[\"pq\"]", vec!["flutter.methods", "pq"]),
    ] {
        let out = dwt(&["flutter", "paper-plate", "-o", o, "--set", set]);
        common::assert_one_line_error(&out, &needles);
    }
    // strip theory (the Goland wing) has no Mach number: M 0.5 used to give M 0's answer under M 0.5's label
    let out = dwt(&["flutter", "goland-wing", "-o", o, "--set", "aero.mach=[0.5]"]);
    common::assert_one_line_error(&out, &["aero.mach", "0.5", "strip theory", "aero.method = \"dlm\""]);
    // a case with no [flutter] section
    let bare = common::case_without("experimental-plate", "flutter");
    let bare = bare.path().to_str().unwrap();
    for extra in [&[][..], &["--method", "pk"][..]] {
        let mut args = vec!["flutter", bare, "-o", o];
        args.extend_from_slice(extra);
        common::assert_one_line_error(&dwt(&args), &["flutter", "no [flutter] section"]);
    }
}

#[test]
fn a_k_list_that_misses_the_flutter_k_is_warned_about() {
    // flutter k is 0.20: a list starting at 0.3 does not bracket it
    let (v, err, _d) = flutter_json(&[
        "--set",
        "aero.reduced_frequencies=[0.3, 0.4, 0.5, 0.6]",
        "--method",
        "pk",
        "--method",
        "k",
    ]);
    println!("{err}");
    assert!(
        err.contains("pk: the flutter reduced frequency") && err.contains("does not bracket"),
        "{err}"
    );
    assert!(
        err.contains("k: at the smallest k 0.3000") && err.contains("add smaller reduced frequencies"),
        "{err}"
    );
    assert!(v["results"][0]["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("bracket")));
}
