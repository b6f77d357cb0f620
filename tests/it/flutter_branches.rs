//! Each branch of a flutter sweep follows a root of its own: on the paper plate no two k-method
//! branches (before: modes 5 and 6 at every k, mode 4 on 167 of them) and no two p-k branches
//! give the same root at any k or velocity, and the onset stays where p-k and k put it.

use serde_json::Value;
use std::process::Command;

fn paper_plate_report() -> Value {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dwt"))
        .args(["flutter", "paper-plate", "--json", "--no-plots", "-o", d])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(&std::fs::read_to_string(dir.path().join("flutter.json")).unwrap()).unwrap()
}

/// s = σ + iω of a V-g point.
fn root(p: &Value) -> (f64, f64) {
    let f = p["frequency_hz"].as_f64().unwrap();
    (p["real_part_1_s"].as_f64().unwrap(), 2.0 * std::f64::consts::PI * f)
}

/// The closest pair of branches, min over points sharing the abscissa `key` of |Δs| / |s|.
fn closest_pair(result: &Value, key: &str) -> (f64, usize, usize, f64) {
    let branches = result["branches"].as_array().unwrap();
    let mut worst = (f64::INFINITY, 0, 0, 0.0);
    for a in 0..branches.len() {
        for b in a + 1..branches.len() {
            for pa in branches[a]["points"].as_array().unwrap() {
                let x = pa[key].as_f64().unwrap();
                let same_x = branches[b]["points"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .filter(|pb| (pb[key].as_f64().unwrap() - x).abs() <= 1e-12 * x.abs());
                for pb in same_x {
                    let (sa, sb) = (root(pa), root(pb));
                    let d = ((sa.0 - sb.0).powi(2) + (sa.1 - sb.1).powi(2)).sqrt() / sa.0.hypot(sa.1).max(1e-12);
                    if d < worst.0 {
                        worst = (d, a + 1, b + 1, x);
                    }
                }
            }
        }
    }
    worst
}

#[test]
fn paper_plate_branches_follow_distinct_roots_and_the_onset_is_unchanged() {
    let v = paper_plate_report();
    let results = v["results"].as_array().unwrap();
    let by = |m: &str| results.iter().find(|r| r["method"] == m).unwrap();
    for (method, key) in [("k", "reduced_frequency"), ("pk", "velocity_m_s")] {
        let r = by(method);
        let (d, a, b, x) = closest_pair(r, key);
        assert!(
            d > 1e-6,
            "{method}: branches {a} and {b} follow one root at {key} = {x} (|Δs|/|s| = {d:e})"
        );
        // every branch keeps its points (the k method may end one whose root leaves, not more)
        let counts: Vec<usize> = r["branches"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b["points"].as_array().unwrap().len())
            .collect();
        assert!(
            counts.iter().filter(|&&c| c == counts[0]).count() >= counts.len() - 1,
            "{method}: {counts:?}"
        );
        // p-k and k: 259.009 m/s at 8.746 Hz (bending-torsion, as before the fix)
        let f = &r["flutter"];
        let (vf, ff) = (f["velocity_m_s"].as_f64().unwrap(), f["frequency_hz"].as_f64().unwrap());
        assert!(
            (vf - 259.009).abs() < 1e-3 && (ff - 8.746).abs() < 1e-3,
            "{method}: {vf} m/s, {ff} Hz"
        );
    }
}
