//! Issue 19 item 6: `dwt study table2` on a small case. Each noisy cell's mean error and its standard error
//! are recomputed here from the per-draw values of table2_draws.csv (grouped by seed: an antithetic pair is
//! one unit), and the stop rule is checked on the draws in the order they were made: a cell stops at the
//! first batch of 16 (after at least 32 draws) whose SE meets the target, or at the cap.

use crate::common::{mean_se, Csv};
use serde_json::Value;
use std::collections::BTreeMap;
use std::process::Command;

/// (seed, error) of the draws where the branch goes first, in draw order.
type Draws = Vec<(u64, f64)>;
/// A cell (points, placement, noise) and its draws: (seed, first onset, branch error).
type Cells = BTreeMap<(String, String, String), Vec<(u64, String, Option<f64>)>>;

#[test]
fn table2_cells_report_their_standard_error_and_stop_by_the_rule() {
    let tmp = tempfile::tempdir().unwrap();
    let (cap, target) = (64usize, 0.2f64);
    let out = Command::new(env!("CARGO_BIN_EXE_dwt"))
        .args([
            "study",
            "table2",
            "experimental-plate",
            "--points",
            "2,4",
            "--noise-percent",
            "0,10",
        ])
        .args([
            "--seeds",
            &cap.to_string(),
            "--se-target-pp",
            &target.to_string(),
            "--json",
            "-o",
        ])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let js: Value = serde_json::from_slice(&out.stdout).unwrap();
    let csv = Csv::read(&tmp.path().join("table2_draws.csv"));
    let col = |n: &str| csv.col(n);
    let (cp, cpl, ce, cs, cf, cb) = (
        col("points"),
        col("placement"),
        col("noise_percent"),
        col("seed"),
        col("first_onset"),
        col("branch_error_percent"),
    );
    // every draw of each cell, in order: (seed, first onset, branch error)
    let mut cells: Cells = BTreeMap::new();
    for f in &csv.rows {
        cells
            .entry((f[cp].clone(), f[cpl].clone(), f[ce].clone()))
            .or_default()
            .push((f[cs].parse().unwrap(), f[cf].clone(), f[cb].parse().ok()));
    }
    let mut checked = 0;
    for row in js["rows"].as_array().unwrap() {
        for c in row["cells"].as_array().unwrap() {
            let e = c["noise_percent"].as_f64().unwrap();
            if e == 0.0 {
                assert_eq!(c["stop"], "deterministic");
                continue;
            }
            let key = (
                row["points"].to_string(),
                row["placement"].as_str().unwrap().to_string(),
                format!("{e}"),
            );
            let draws = &cells[&key];
            let n = draws.len();
            assert_eq!(n as u64, c["seeds"].as_u64().unwrap(), "{key:?}");
            let branch = |k: usize| -> Draws {
                draws[..k]
                    .iter()
                    .filter(|d| d.1 == "branch")
                    .filter_map(|d| d.2.map(|v| (d.0, v)))
                    .collect()
            };
            let (mean, se) = mean_se(&branch(n));
            let got_se = c["se_error_percent"].as_f64().unwrap();
            assert!(
                (mean - c["mean_error_percent"].as_f64().unwrap()).abs() < 1e-4,
                "{key:?} mean"
            );
            assert!(
                (se - got_se).abs() <= 1e-3 * se.max(1e-3),
                "{key:?}: SE {got_se} against {se}"
            );
            // the counts of what went first
            let count = |w: &str| draws.iter().filter(|d| d.1 == w).count() as u64;
            assert_eq!(count("other_branch"), c["other_branch_first"].as_u64().unwrap());
            assert_eq!(count("divergence"), c["divergence_first"].as_u64().unwrap());
            // antithetic pairs: every seed twice, once with each sign
            assert!(n.is_multiple_of(2));
            // the stop rule, on the draws in order: batches of 16, stop at the first that meets it
            assert!(n.is_multiple_of(16) && n <= cap, "{key:?}: {n} draws");
            match c["stop"].as_str().unwrap() {
                "se_target" => assert!(n >= 32 && se <= target, "{key:?}: stopped at SE {se} with {n} draws"),
                "cap" => assert!(n == cap && se > target, "{key:?}: cap with SE {se}"),
                s => panic!("{key:?}: stop {s}"),
            }
            for k in (32..n).step_by(16) {
                assert!(
                    mean_se(&branch(k)).1 > target,
                    "{key:?}: the SE met the target at {k} draws already"
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 4, "two point counts × two placements, one noisy level");
}
