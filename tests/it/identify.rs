//! Modal identification and flutter-onset prediction (src/identify/, `dwt test`, `dwt identify`) against the
//! loop's eigenvalues and analytic cases (docs/identify.md).

use dwt::identify::margin::zimmerman_weissenburger;
use nalgebra::{Complex, DMatrix};
use serde_json::Value;
use std::process::Command;

fn dwt(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn campaign(case: &str, extra: &[&str], out: &std::path::Path) -> Value {
    let mut args = vec!["test", case, "--json", "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (ok, stdout, stderr) = dwt(&args);
    assert!(ok, "dwt test {case} failed: {stderr}");
    serde_json::from_str(&stdout).unwrap()
}

/// Noise-free plucks: the coupling pair's frequency within 0.5 % and damping ratio within 10 % of the
/// loop's eigenvalue nearest to it (computed from the linear loop, not from the records) at every test
/// point; the campaign's own prediction lands within 2 % of the eigen answer.
fn coupling_pair_matches_the_eigenvalues(case: &str) {
    {
        let dir = tempfile::tempdir().unwrap();
        let c = campaign(case, &["--noise-percent", "0", "--replicates", "2"], dir.path());
        let pair = [
            c["critical_mode"].as_u64().unwrap(),
            c["partner_mode"].as_u64().unwrap(),
        ];
        let points = c["test_points"].as_array().unwrap();
        assert!(points.len() >= 5, "{case}: {} test points", points.len());
        for p in points {
            for k in pair {
                let (m, e) = (&p["modes"][k as usize - 1], &p["eigen"][k as usize - 1]);
                // a mode damped beyond ζ 0.5 is outside what the physical-mode selection keeps: it must be
                // reported lost, not wrong (the paper plate's mode 1 reaches ζ 0.52 at 233 m/s)
                if e["damping_ratio"].as_f64().unwrap() > 0.5 {
                    assert!(m.is_null(), "{case} mode {k}: {m} kept at ζ {}", e["damping_ratio"]);
                    continue;
                }
                let rel = |key: &str| (m[key].as_f64().unwrap() / e[key].as_f64().unwrap() - 1.0).abs();
                println!("{case} {:.1} m/s mode {k}: {m} vs {e}", p["velocity_m_s"]);
                assert!(rel("frequency_hz") < 0.005, "{case} mode {k}: frequency {m} vs {e}");
                assert!(rel("damping_ratio") < 0.10, "{case} mode {k}: damping {m} vs {e}");
            }
        }
        let err = c["error_percent"].as_f64().unwrap();
        assert!(
            err.abs() < 2.0,
            "{case}: predicted {} vs eigen {}",
            c["predicted_flutter_speed_m_s"],
            c["eigen_flutter_speed_m_s"]
        );
    }
}

/// 5 % sensor noise, test points up to 0.9 × the predicted onset: the ZW-margin prediction within 2 % of
/// the loop's eigenvalue answer on both plates, seed 1. Not every seed passes: over 50 seeds the paper
/// plate is within 2 % in 42 and the experimental plate in 49 (scripts/identify_coverage.sh,
/// docs/identify.md).
#[test]
fn identified_coupling_pair_matches_the_loop_eigenvalues_experimental_plate() {
    coupling_pair_matches_the_eigenvalues("experimental-plate");
}

/// The paper plate's pair is (2, 1); mode 1, a hump mode whose damping ratio rises to 0.39 at 218 m/s, was
/// 0.41 % and 0.62 % high in frequency at 203 and 218 m/s while ERA was truncated to order 24 on the
/// ~100-state loop; a noise-free record now gets the order its singular values carry (up to 60).
#[test]
fn identified_coupling_pair_matches_the_loop_eigenvalues_paper_plate() {
    coupling_pair_matches_the_eigenvalues("paper-plate");
}

#[test]
fn margin_prediction_at_five_percent_noise_is_within_two_percent() {
    for case in ["paper-plate", "experimental-plate"] {
        let dir = tempfile::tempdir().unwrap();
        let c = campaign(
            case,
            &["--noise-percent", "5", "--method", "margin", "--seed", "1"],
            dir.path(),
        );
        let (pv, ev) = (
            c["predicted_flutter_speed_m_s"].as_f64().unwrap(),
            c["eigen_flutter_speed_m_s"].as_f64().unwrap(),
        );
        let last = c["test_points"].as_array().unwrap().last().unwrap()["velocity_m_s"]
            .as_f64()
            .unwrap();
        assert!(last < ev, "{case}: a test point at {last} m/s beyond the onset {ev}");
        assert!((pv / ev - 1.0).abs() < 0.02, "{case}: predicted {pv} vs eigen {ev}");
        assert!(dir.path().join("test_campaign.png").exists());
    }
}

/// Random forcing is identified input-output (the applied forces and the point motions, `okid`): on the
/// paper plate at 5 % noise the margin predicts within 2 % of the sampled loop's eigenvalues, with its
/// interval covering them; the hump mode damped beyond ζ 0.5 at the last point is printed as lost, with
/// the loop's root beside it, never as NaN.
#[test]
fn random_excitation_predicts_the_onset_and_lost_modes_are_not_nan() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let args = [
        "test",
        "paper-plate",
        "--excitation",
        "random",
        "--noise-percent",
        "5",
        "--seed",
        "1",
        "-o",
        d,
    ];
    let (ok, out, err) = dwt(&args);
    assert!(ok, "{err}");
    assert!(out.contains("lost (eig") && !out.contains("NaN"), "{out}");
    let c: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("test_campaign.json")).unwrap()).unwrap();
    assert_eq!(c["record_s"], 8.0, "the random record's default");
    let (pv, ev) = (
        c["predicted_flutter_speed_m_s"].as_f64().unwrap(),
        c["eigen_flutter_speed_m_s"].as_f64().unwrap(),
    );
    assert!((pv / ev - 1.0).abs() < 0.02, "predicted {pv} vs eigen {ev}");
    assert_eq!(c["interval_covers_eigen"], true, "{}", c["interval_95_m_s"]);
    assert!(c["warnings"].as_array().unwrap().is_empty(), "{}", c["warnings"]);
}

/// A 2-DOF section M q̈ + C q̇ + (K + q_d A) q = 0 with a non-symmetric aero stiffness: the dynamic pressure
/// where its eigenvalues cross (bisection on the largest real part, nalgebra's eigenvalues) is where the
/// ZW margin of its two poles is zero; below it F > 0, above it F < 0.
#[test]
fn zw_margin_vanishes_at_the_eigenvalue_flutter_point_of_a_two_dof_system() {
    let m = DMatrix::from_row_slice(2, 2, &[1.0, 0.2, 0.2, 0.5]);
    let k = DMatrix::from_row_slice(2, 2, &[400.0, 0.0, 0.0, 1600.0]);
    let c = DMatrix::from_row_slice(2, 2, &[0.4, 0.0, 0.0, 0.8]);
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -0.4]);
    let poles = |qd: f64| -> Vec<Complex<f64>> {
        let mi = m.clone().try_inverse().unwrap();
        let mut s = DMatrix::zeros(4, 4);
        s.view_mut((0, 2), (2, 2)).copy_from(&DMatrix::identity(2, 2));
        s.view_mut((2, 0), (2, 2)).copy_from(&(-&mi * (&k + &a * qd)));
        s.view_mut((2, 2), (2, 2)).copy_from(&(-&mi * &c));
        let mut p: Vec<Complex<f64>> = s.complex_eigenvalues().iter().filter(|z| z.im > 0.0).cloned().collect();
        p.sort_by(|x, y| x.im.total_cmp(&y.im));
        p
    };
    let top = |qd: f64| poles(qd).iter().map(|p| p.re).fold(f64::MIN, f64::max);
    let (mut lo, mut hi) = (0.0, 5000.0);
    assert!(top(lo) < 0.0 && top(hi) > 0.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if top(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let qf = 0.5 * (lo + hi);
    let f = |qd: f64| {
        let p = poles(qd);
        assert_eq!(p.len(), 2, "two oscillatory modes at q = {qd}");
        zimmerman_weissenburger(p[0], p[1])
    };
    let scale = f(0.0).abs();
    assert!(f(qf).abs() < 1e-9 * scale, "F(q_f = {qf}) = {} (F(0) = {scale})", f(qf));
    assert!(f(0.9 * qf) > 0.0 && f(1.05 * qf) < 0.0);
}

/// The records `dwt test --write-records` writes (the DwtLoop FMU's CSV under fmpy) give `dwt identify`
/// the same onset as the campaign, noise-free.
#[test]
fn identify_on_written_records_predicts_the_campaigns_onset() {
    let dir = tempfile::tempdir().unwrap();
    let c = campaign(
        "experimental-plate",
        &[
            "--noise-percent",
            "0",
            "--replicates",
            "2",
            "--points",
            "6",
            "--write-records",
        ],
        dir.path(),
    );
    let mut files: Vec<String> = Vec::new();
    let mut speeds: Vec<String> = Vec::new();
    for (i, p) in c["test_points"].as_array().unwrap().iter().enumerate() {
        let v = p["velocity_m_s"].as_f64().unwrap();
        files.push(
            dir.path()
                .join(format!("test_point_{}_{v:.2}_m_s.csv", i + 1))
                .display()
                .to_string(),
        );
        speeds.push(format!("{v}"));
    }
    let sp = speeds.join(",");
    let out = dir.path().join("id");
    let mut args = vec!["identify", "--json", "--speeds", &sp, "-o", out.to_str().unwrap()];
    args.extend(files.iter().map(|s| s.as_str()));
    let (ok, stdout, stderr) = dwt(&args);
    assert!(ok, "{stderr}");
    let id: Value = serde_json::from_str(&stdout).unwrap();
    let (a, b) = (
        id["predicted_flutter_speed_m_s"].as_f64().unwrap(),
        c["predicted_flutter_speed_m_s"].as_f64().unwrap(),
    );
    assert!((a / b - 1.0).abs() < 0.01, "identify {a} vs test {b}");
    assert!((a / c["eigen_flutter_speed_m_s"].as_f64().unwrap() - 1.0).abs() < 0.02);
    // records without their forces can only be identified output-only, which is said to be unvalidated
    args.extend(["--excitation", "random"]);
    let (_, _, stderr) = dwt(&args);
    assert!(
        stderr.contains("without the forces") && stderr.contains("not validated"),
        "{stderr}"
    );
}

#[test]
fn bad_input_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, _, err) = dwt(&["test", "paper-plate", "--up-to", "1.5"]);
    assert!(!ok && err.contains("--up-to") && err.contains("1.5"), "{err}");
    let (ok, _, err) = dwt(&["test", "paper-plate", "--up-to", "0"]);
    assert!(!ok && err.contains("--up-to"), "{err}");
    let empty = dir.path().join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    let (ok, _, err) = dwt(&["identify", empty.to_str().unwrap(), "--speeds", "100"]);
    assert!(!ok && err.contains("empty"), "{err}");
    let body: String = (0..50)
        .map(|k| format!("{},{}\n", k as f64 * 1e-3, (k as f64).sin()))
        .collect();
    let nocol = dir.path().join("nocol.csv");
    std::fs::write(&nocol, format!("\"time\",\"other\"\n{body}")).unwrap();
    let (ok, _, err) = dwt(&["identify", nocol.to_str().unwrap(), "--speeds", "100"]);
    assert!(
        !ok && err.contains("point_displacement") && err.contains("matches no column"),
        "{err}"
    );
    let nan = dir.path().join("nan.csv");
    std::fs::write(&nan, format!("\"time\",\"point_displacement[1]\"\n{body}0.05,NaN\n")).unwrap();
    let (ok, _, err) = dwt(&["identify", nan.to_str().unwrap(), "--speeds", "100"]);
    assert!(
        !ok && err.contains("row 51") && err.contains("point_displacement[1]") && err.contains("NaN"),
        "{err}"
    );
    let good = dir.path().join("good.csv");
    std::fs::write(&good, format!("\"time\",\"point_displacement[1]\"\n{body}")).unwrap();
    let (ok, _, err) = dwt(&["identify", good.to_str().unwrap()]);
    assert!(!ok && err.contains("no speed") && err.contains("--speeds"), "{err}");
}

/// Seeded campaigns on the experimental plate at 5 % noise (the measure's statistics, in small: the
/// 50-campaign tables are in docs/identify.md): the margin within 2 % of the sampled loop's eigenvalues in
/// every campaign, its interval covering them in at least `covers` of `seeds`.
fn seeded_campaigns(excitation: &str, seeds: u64, covers: usize) {
    let results: Vec<(f64, bool)> = std::thread::scope(|sc| {
        let runs: Vec<_> = (1..=seeds)
            .map(|seed| {
                sc.spawn(move || {
                    let dir = tempfile::tempdir().unwrap();
                    let seed = seed.to_string();
                    let c = campaign(
                        "experimental-plate",
                        &["--excitation", excitation, "--noise-percent", "5", "--seed", &seed],
                        dir.path(),
                    );
                    (
                        c["error_percent"].as_f64().unwrap(),
                        c["interval_covers_eigen"].as_bool().unwrap(),
                    )
                })
            })
            .collect();
        runs.into_iter().map(|r| r.join().unwrap()).collect()
    });
    assert!(results.iter().all(|(e, _)| e.abs() < 2.0), "{excitation}: {results:?}");
    let n = results.iter().filter(|(_, c)| *c).count();
    assert!(
        n >= covers,
        "{excitation}: the interval covers {n} of {seeds}: {results:?}"
    );
}

#[test]
fn seeded_pluck_campaigns_predict_within_two_percent_and_their_intervals_cover() {
    seeded_campaigns("pluck", 6, 5);
}

#[test]
fn seeded_random_campaigns_predict_within_two_percent() {
    // the random margin's interval misses its +1.1 % bias in 11 of 50 (docs/identify.md): 3 of 4 asked
    seeded_campaigns("random", 4, 3);
}
