//! Issue 19 items 5 and 6 on the paper plate.
//!
//! Item 5, "placement that keeps the mechanism": every spillover-aware set (2 to 5 points) flutters on the
//! truth's branch, within 2 % of the reference's flutter frequency, checked with a second solver (`dwt loop`'s
//! p-k sweep of the same loop against the search's continuation); and the seeded shape noise follows the
//! nodes, not the order they are listed in.
//!
//! Item 6, "a Monte Carlo that means something": `dwt study table2` reports each noisy cell's standard error
//! at or under 0.25 percentage points (recomputed here from its per-draw CSV) and its counts of draws that go
//! unstable on another branch or diverge first; its draws are those `dwt loop` solves for the same seed with
//! the nodes listed in another order.

use crate::common::{mean_se, Csv};
use dwt::dwt_flutter::study::{draw, FirstOnset};
use dwt::dwt_flutter::LoopSpec;
use serde_json::Value;
use std::process::Command;

fn json_in(dir: &std::path::Path, args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_dwt"))
        .args(args)
        .args(["--json", "-o"])
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn json_of(args: &[&str]) -> Value {
    json_in(tempfile::tempdir().unwrap().path(), args)
}

fn nodes_arg(v: &[u64]) -> String {
    v.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(",")
}

#[test]
fn the_spillover_sets_flutter_on_the_reference_branch() {
    for j in 2..=5 {
        let p = json_of(&[
            "place",
            "paper-plate",
            "--placement",
            "spillover",
            "--points",
            &j.to_string(),
            "--no-plots",
        ]);
        let s = &p["search"];
        let ids: Vec<u64> = p["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|q| q["node_id"].as_u64().unwrap())
            .collect();
        assert_eq!(ids.len(), j);
        let nodes = nodes_arg(&ids);
        let (dv, df) = (
            s["speed_error_percent"].as_f64().unwrap(),
            s["frequency_error_percent"].as_f64().unwrap(),
        );
        println!(
            "{j} points [{nodes}]: speed {dv:+.3} %, frequency {df:+.3} % ({:.3} Hz against {:.3} Hz); {} sets scored, {} rejected for another branch",
            s["flutter_frequency_hz"], s["reference_frequency_hz"], s["sets_scored"], s["rejected_other_branch"]
        );
        assert_eq!(s["frequency_tolerance_percent"].as_f64(), Some(2.0));
        assert!(df.abs() <= 2.0, "{j} points, the search's own account: {df:+.3} %");
        if j == 3 {
            // the rule turned sets away here: speed alone admits another branch (the EfI start among them)
            assert!(s["rejected_other_branch"].as_u64().unwrap() > 0, "{s}");
            assert!(s["start_score_percent"].is_null(), "{s}");
        }
        // a second solver: `dwt loop` on these nodes solves the same loop by a p-k sweep over every branch
        let l = json_of(&["loop", "paper-plate", "--nodes", &nodes]);
        let f = l["flutter_frequency_hz"].as_f64().unwrap();
        let f_ref = l["reference_frequency_hz"].as_f64().unwrap();
        assert!((f_ref - s["reference_frequency_hz"].as_f64().unwrap()).abs() < 1e-9 * f_ref);
        assert!(
            (f / f_ref - 1.0).abs() <= 0.02,
            "{j} points, p-k: {f} Hz against {f_ref} Hz"
        );
        // the search's speed and frequency are the loop's (continuation and p-k agree to 1e-4 % here)
        let e = 100.0 * (l["pk_speed_m_s"].as_f64().unwrap() / l["reference_speed_m_s"].as_f64().unwrap() - 1.0);
        assert!(
            (e - dv).abs() < 0.01,
            "{j} points: p-k {e:+.4} % against the search's {dv:+.4} %"
        );
        assert!(
            (100.0 * (f / f_ref - 1.0) - df).abs() < 0.05,
            "{j} points: {f} Hz, {df:+.4} %"
        );
    }
}

/// The issue's set: +0.03 % in speed at 7.63 Hz, on another branch than the reference's 8.75 Hz. Its speed
/// alone would make it the best set; the frequency is what turns it away.
#[test]
fn the_speed_only_set_of_the_issue_flutters_on_another_branch() {
    let l = json_of(&["loop", "paper-plate", "--nodes", "91,100,21"]);
    let f = l["flutter_frequency_hz"].as_f64().unwrap();
    let f_ref = l["reference_frequency_hz"].as_f64().unwrap();
    let e = l["error_percent"].as_f64().unwrap();
    println!("[91, 100, 21]: {f:.3} Hz against {f_ref:.3} Hz, speed {e:+.3} %");
    assert!(e.abs() < 0.1, "{e}");
    assert!((f / f_ref - 1.0).abs() > 0.02, "{f} Hz against {f_ref} Hz");
}

/// The Monte Carlo draws of `dwt study table2` / `dwt demo`: the same seed and sign give the same draw
/// whatever the order of the points.
#[test]
fn monte_carlo_draws_do_not_depend_on_the_order_of_the_nodes() {
    let lc = dwt::case::load("paper-plate", &[]).unwrap();
    let s = dwt::pipeline::dwt_loop::loop_setup(&lc).unwrap();
    let (t, c) = (&s.truth, &s.candidates);
    let a = LoopSpec::nominal(vec![60, 100, 91], 3);
    let b = LoopSpec::nominal(vec![91, 60, 100], 3);
    let mut moved = false;
    for (seed, sign) in [(1000, 1), (1000, -1), (1001, 1)] {
        let (x, y) = (draw(t, c, &a, 10.0, seed, sign), draw(t, c, &b, 10.0, seed, sign));
        let (vx, vy) = (x.branch_speed_m_s.unwrap(), y.branch_speed_m_s.unwrap());
        assert!(
            (vx - vy).abs() <= 1e-9 * vx,
            "seed {seed} sign {sign}: {vx} against {vy}"
        );
        assert_eq!(x.first, y.first);
        moved |= (vx / t.start.velocity_m_s - 1.0).abs() > 1e-6;
        assert_ne!(x.first, FirstOnset::None);
    }
    assert!(moved, "the noise moved no draw");
}

/// `dwt study table2 paper-plate` at 3 points with its default rule (SE ≤ 0.25 pp, at most 1024 draws).
#[test]
fn table2_meets_the_standard_error_bound_and_counts_what_goes_first() {
    let tmp = tempfile::tempdir().unwrap();
    let js = json_in(tmp.path(), &["study", "table2", "paper-plate", "--points", "3"]);
    assert_eq!(js["se_target_pp"].as_f64(), Some(0.25));
    assert_eq!(js["se_target_met"], Value::Bool(true), "{}", js["rows"]);
    let csv = Csv::read(&tmp.path().join("table2_draws.csv"));
    let col = |n: &str| csv.col(n);
    let (cpl, ce, cs, csg, cf, cb, cd) = (
        col("placement"),
        col("noise_percent"),
        col("seed"),
        col("sign"),
        col("first_onset"),
        col("branch_error_percent"),
        col("divergence_speed_m_s"),
    );
    let rows = &csv.rows;
    let mut noisy = 0;
    for row in js["rows"].as_array().unwrap() {
        let placement = row["placement"].as_str().unwrap();
        let ids: Vec<u64> = row["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_u64().unwrap())
            .collect();
        if placement == "spillover" {
            let df = row["nominal_frequency_error_percent"].as_f64().unwrap();
            assert!(
                df.abs() <= 2.0,
                "{ids:?}: the nominal loop flutters {df:+.3} % from the reference"
            );
        }
        for c in row["cells"].as_array().unwrap() {
            let e = c["noise_percent"].as_f64().unwrap();
            if e == 0.0 {
                continue;
            }
            let draws: Vec<&Vec<String>> = rows
                .iter()
                .filter(|r| r[cpl] == placement && r[ce].parse::<f64>().unwrap() == e)
                .collect();
            assert_eq!(draws.len() as u64, c["seeds"].as_u64().unwrap());
            let branch: Vec<(u64, f64)> = draws
                .iter()
                .filter(|r| r[cf] == "branch")
                .map(|r| (r[cs].parse().unwrap(), r[cb].parse().unwrap()))
                .collect();
            let (mean, se) = mean_se(&branch);
            let got = c["se_error_percent"].as_f64().unwrap();
            println!(
                "{placement} {ids:?} at {e} %: {} draws, mean {mean:+.3} %, SE {se:.3} pp (JSON {got:.3}), {} other branch / {} divergence first",
                draws.len(), c["other_branch_first"], c["divergence_first"]
            );
            assert!(se <= 0.25 && got <= 0.25, "{placement} {e} %: SE {se} / {got}");
            assert!(
                (se - got).abs() <= 1e-3 * se,
                "{placement} {e} %: SE {got} against {se}"
            );
            assert!((mean - c["mean_error_percent"].as_f64().unwrap()).abs() < 1e-4);
            assert_eq!(c["stop"], "se_target");
            let count = |w: &str| draws.iter().filter(|r| r[cf] == w).count() as u64;
            assert_eq!(count("other_branch"), c["other_branch_first"].as_u64().unwrap());
            assert_eq!(count("divergence"), c["divergence_first"].as_u64().unwrap());
            assert_eq!(
                count("branch") + count("other_branch") + count("divergence") + count("none"),
                draws.len() as u64
            );
            noisy += 1;
        }
        // the first two + draws at 10 %, solved again by `dwt loop` (p-k over every branch) with the nodes
        // listed backwards: the same noise, the same flutter and divergence speeds
        let reversed: Vec<u64> = ids.iter().rev().copied().collect();
        let plus: Vec<&Vec<String>> = rows
            .iter()
            .filter(|r| r[cpl] == placement && r[ce] == "10" && r[csg] == "1")
            .take(2)
            .collect();
        assert_eq!(plus.len(), 2);
        for r in plus {
            let l = json_of(&[
                "loop",
                "paper-plate",
                "--nodes",
                &nodes_arg(&reversed),
                "--noise-percent",
                "10",
                "--seed",
                &r[cs],
            ]);
            let v_ref = l["reference_speed_m_s"].as_f64().unwrap();
            let pk_error = 100.0 * (l["pk_speed_m_s"].as_f64().unwrap() / v_ref - 1.0);
            let mc_error: f64 = r[cb].parse().unwrap();
            assert!(
                (pk_error - mc_error).abs() < 0.01,
                "seed {}: p-k {pk_error:+.4} % against {mc_error:+.4} %",
                r[cs]
            );
            if let (Some(dl), Ok(dm)) = (l["divergence_speed_m_s"].as_f64(), r[cd].parse::<f64>()) {
                assert!(
                    (dl / dm - 1.0).abs() < 1e-6,
                    "seed {}: divergence {dl} against {dm}",
                    r[cs]
                );
            }
        }
    }
    assert_eq!(noisy, 4, "two placements × two noisy levels");
}
