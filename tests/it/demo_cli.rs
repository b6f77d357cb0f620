//! `dwt demo --json` on the small built-in experimental plate: the report and every figure it names exist
//! (PNG files), report.html embeds each figure, the FMUs were built, and the headline numbers are those of
//! `dwt flutter` and `dwt loop` run separately on the same case (the demo reuses no number of theirs: it
//! computes each stage once itself).

use serde_json::Value;
use std::process::{Command, Output};

fn dwt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap()
}

fn json_of(args: &[&str], dir: &std::path::Path) -> Value {
    let mut a: Vec<&str> = args.to_vec();
    let d = dir.to_str().unwrap().to_string();
    a.extend(["--json", "-o", &d]);
    let out = dwt(&a);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn demo_writes_its_report_and_its_headline_equals_flutter_and_loop() {
    let tmp = tempfile::tempdir().unwrap();
    let case = "experimental-plate";
    let demo = json_of(&["demo", case, "--seeds", "2"], &tmp.path().join("demo"));
    let report = std::path::PathBuf::from(demo["report"].as_str().unwrap());
    let text = std::fs::read_to_string(&report).unwrap();
    let html = std::fs::read_to_string(demo["report_html"].as_str().unwrap()).unwrap();
    let figures: Vec<&str> = demo["figures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert!(figures.len() >= 8, "{figures:?}");
    let dir = report.parent().unwrap();
    for f in &figures {
        let bytes = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!(&bytes[1..4], b"PNG", "{f} is not a PNG");
        assert!(text.contains(&format!("]({f})")), "report.md does not show {f}");
    }
    assert_eq!(html.matches("data:image/png;base64,").count(), figures.len());
    for id in ["DwtLoop", "DwtRig", "DwtAero", "DwtController"] {
        assert!(dir.join("fmu").join(format!("{id}.fmu")).is_file(), "{id}.fmu");
    }
    assert!(dir.join("fmu/DwtSystem.ssp").is_file());

    let flutter = json_of(&["flutter", case], &tmp.path().join("flutter"));
    let lp = json_of(&["loop", case], &tmp.path().join("loop"));
    let same = |a: &Value, b: &Value, what: &str| {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        assert!((a - b).abs() <= 1e-9 * b.abs(), "{what}: demo {a} against {b}");
    };
    same(
        &demo["reference_flutter_speed_m_s"],
        &flutter["flutter_speed_m_s"],
        "reference flutter speed",
    );
    same(
        &demo["reference_flutter_frequency_hz"],
        &flutter["flutter_frequency_hz"],
        "reference flutter frequency",
    );
    same(
        &demo["dwt_flutter_speed_m_s"],
        &lp["flutter_speed_m_s"],
        "DWT flutter speed",
    );
    same(
        &demo["truth_reference_speed_m_s"],
        &lp["reference_speed_m_s"],
        "truth's reference",
    );
    assert_eq!(demo["points"], lp["points"]);
    // the report states the same numbers
    let v = demo["dwt_flutter_speed_m_s"].as_f64().unwrap();
    assert!(
        text.contains(&format!("{v:.2} m/s")),
        "report.md lacks the DWT speed {v:.2}"
    );
    let t = demo["stage_times_s"].as_array().unwrap();
    assert!(t.len() >= 8 && t.iter().all(|s| s["seconds"].as_f64().unwrap() >= 0.0));
    // the H∞ force loop's γ and whether it meets its spec: in demo.json, the headline and the warnings
    let c = &demo["controller"];
    let norm = c["hinf_norm"].as_f64().unwrap();
    assert!(c["gamma"].as_f64().unwrap() >= norm * (1.0 - 1e-6), "{c}");
    assert_eq!(c["spec_met"], norm <= 1.0);
    let said = if norm <= 1.0 { "(spec met)" } else { "(spec NOT MET)" };
    assert!(text.contains(said), "report.md lacks {said}");
    let warned = demo["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("does not meet its spec"));
    assert_eq!(warned, norm > 1.0);
    assert!(!demo["exciter_mass_loading"].as_array().unwrap().is_empty());

    // the flutter-test section is `dwt test CASE` with its defaults: the same test points, prediction,
    // interval and eigenvalue answer, in demo.json, the headline and the section with its figure
    let test = json_of(&["test", case], &tmp.path().join("test"));
    let dc = &demo["test_campaign"];
    for k in [
        "predicted_flutter_speed_m_s",
        "eigen_flutter_speed_m_s",
        "next_safe_speed_m_s",
    ] {
        same(&dc[k], &test[k], k);
    }
    assert_eq!(dc["interval_95_m_s"], test["interval_95_m_s"]);
    let speeds = |v: &Value| -> Vec<f64> {
        v["test_points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["velocity_m_s"].as_f64().unwrap())
            .collect()
    };
    assert_eq!(speeds(dc), speeds(&test));
    assert!(speeds(dc).len() >= 3);
    assert!(text.contains("## Flutter test campaign"));
    assert!(figures.contains(&"test_campaign.png"), "{figures:?}");
    let p = dc["predicted_flutter_speed_m_s"].as_f64().unwrap();
    assert!(
        text.contains(&format!("{p:.2} m/s, 95 % interval")),
        "report.md lacks the prediction {p:.2}"
    );
}

#[test]
fn demo_refuses_a_bad_seed_count_in_one_line() {
    let out = dwt(&["demo", "experimental-plate", "--seeds", "0"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--seeds 0") && err.lines().count() <= 2, "{err}");
}
