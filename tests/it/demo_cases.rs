//! Issue 19 item 7: `dwt demo` on cases it was not written for (the built-in Goland wing and the corpus's
//! swept plate, tests/data/corpus/swept-plate.toml) writes a report with none of the paper plate's text or
//! columns, no non-finite number, and a "Stages that failed" section naming each stage that failed (exit
//! status 3), or none (status 0). Few draws per cell and one Mach number keep it short (none on the Goland wing, whose strip theory has
//! no Mach number: the report says so).

use serde_json::Value;
use std::process::Command;

fn demo(case: &str, mach: Option<&str>) -> Value {
    let tmp = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dwt"))
        .args(["demo", case, "--seeds", "2", "--json"])
        .args(mach.map(|m| ["--mach", m]).iter().flatten())
        .arg("-o")
        .arg(tmp.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    let code = out.status.code();
    assert!(matches!(code, Some(0) | Some(3)), "{case}: status {code:?}: {err}");
    let js: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{case}: {e}: {err}"));
    let report = std::fs::read_to_string(tmp.path().join("report.md")).unwrap();
    for paper_only in ["259 m/s", "33 mm", "545 m/s", "paper 0 %", "NASTRAN", "ZONA6"] {
        assert!(!report.contains(paper_only), "{case}: the report says \"{paper_only}\"");
    }
    // no non-finite number in the text (words such as "inflow" are not numbers)
    for w in report.split(|c: char| !(c.is_alphanumeric() || c == '.' || c == '-' || c == '+')) {
        let t = w.trim_matches(|c| c == '.' || c == '+' || c == '-').to_lowercase();
        assert!(
            t != "nan" && t != "inf" && t != "infinity",
            "{case}: \"{w}\" in the report"
        );
    }
    let failed = js["stages_failed"].as_array().unwrap();
    if failed.is_empty() {
        assert_eq!(code, Some(0), "{case}");
        assert!(!report.contains("Stages that failed"));
    } else {
        assert_eq!(code, Some(3), "{case}: stages failed but status {code:?}");
        assert!(report.contains("## Stages that failed"), "{case}");
        assert!(err.contains("stage(s) failed"), "{case}: stderr {err}");
        for f in failed {
            let stage = f["stage"].as_str().unwrap();
            assert!(report.contains(stage), "{case}: the report does not name {stage}");
        }
    }
    // an unmet H∞ spec and exciters heavier than the modes they load are said in the headline, as a
    // warning in the report, on stderr and in demo.json
    let said = |what: &str| {
        let in_json = js["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains(what));
        in_json && report.contains("**Warning:** ") && report.contains(what) && err.contains(what)
    };
    if let Some(met) = js["controller"]["spec_met"].as_bool() {
        assert_eq!(report.contains("(spec NOT MET)"), !met, "{case}");
        assert_eq!(said("does not meet its spec"), !met, "{case}: {err}");
    }
    if let Some(loads) = js["exciter_mass_loading"].as_array() {
        let heavy = loads.iter().any(|l| l["ratio"].as_f64().unwrap() >= 1.0);
        assert_eq!(said("moving mass"), heavy, "{case}: {loads:?}");
    }
    // the claims about the built DwtLoop are the measured ones
    if let Some(checks) = js["fmu_checks"].as_array() {
        let g: Vec<f64> = checks.iter().map(|c| c["growth_rate_1_s"].as_f64().unwrap()).collect();
        assert!(g.iter().all(|g| g.is_finite()), "{case}: {g:?}");
        assert_eq!(report.contains("# decays"), g[0] < 0.0, "{case}: {g:?}");
        assert_eq!(report.contains("# grows"), g[1] > 0.0, "{case}: {g:?}");
    }
    js
}

#[test]
fn demo_on_the_goland_wing_writes_an_honest_report() {
    let js = demo("goland-wing", None);
    // a built-in case: every stage is done (the FMU family built and its DwtLoop checked included)
    assert_eq!(js["stages_failed"], serde_json::json!([]), "{}", js["stages_failed"]);
    assert!(
        js["fmu_checks"].as_array().is_some_and(|c| !c.is_empty()),
        "{}",
        js["fmu_checks"]
    );
    // the Goland wing's H∞ loop cannot meet its spec (γ about 10): the check above is not vacuous here
    assert_eq!(js["controller"]["spec_met"], false, "{}", js["controller"]);
    // strip theory has no Mach number: with no --mach the section says so instead of a flat line
    let mach = js["mach_study"]
        .as_str()
        .unwrap_or_else(|| panic!("{}", js["mach_study"]));
    assert!(mach.contains("strip theory"), "{mach}");
}

#[test]
fn demo_on_the_swept_plate_writes_an_honest_report() {
    let _ = demo(
        &format!("{}/tests/data/corpus/swept-plate.toml", env!("CARGO_MANIFEST_DIR")),
        Some("0.3"),
    );
}
