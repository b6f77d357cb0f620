//! What a user sees around the numbers: progress on stderr (a line per stage when stderr is not a
//! terminal, nothing with --quiet, stdout pure JSON with --json), each command's own output folder,
//! `dwt place` following the case's [loop], a divergence that does not occur printed as none/null,
//! and clear refusals and remarks for negative delays, more points than modes and a kilometre span.

use std::path::Path;
use std::process::{Command, Output};

fn dwt_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dwt"))
        .current_dir(cwd)
        .args(args)
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn ok(out: &Output) -> (String, String) {
    let (o, e) = (text(&out.stdout), text(&out.stderr));
    assert!(out.status.success(), "failed:\n{e}");
    (o, e)
}

// A small table2: one point count, one noise level, one seed (a few seconds).
const TABLE2: [&str; 10] = [
    "study",
    "table2",
    "experimental-plate",
    "--points",
    "2",
    "--noise-percent",
    "0",
    "--seeds",
    "1",
    "-o",
];

#[test]
fn study_progress_is_a_line_per_stage_on_a_pipe_and_nothing_with_quiet() {
    let d = tempfile::tempdir().unwrap();
    let o = d.path().to_str().unwrap();
    let (_, err) = ok(&dwt_in(d.path(), &[&TABLE2[..], &[o]].concat()));
    // stderr is a pipe here: one line per stage, each starting "dwt: "
    for stage in [
        "dwt: the DWT truth",
        "dwt: spillover-aware placement of 2 points",
        "dwt: Table 2 cells (2 steps)",
    ] {
        assert!(err.contains(stage), "no {stage:?} in:\n{err}");
    }
    assert!(err.lines().all(|l| l.starts_with("dwt: ")), "{err}");
    // no bar drawing (carriage returns, escape sequences) into a log
    assert!(!err.contains('\r') && !err.contains('\u{1b}'), "{err:?}");
    let (out, err) = ok(&dwt_in(d.path(), &[&TABLE2[..], &[o, "--quiet"]].concat()));
    assert_eq!(err, "", "--quiet: stderr should be empty");
    assert!(out.contains("Table 2 equivalent"));
    let (out, err) = ok(&dwt_in(d.path(), &[&TABLE2[..], &[o, "--json"]].concat()));
    let v: serde_json::Value = serde_json::from_str(&out).expect("--json: stdout is one JSON object");
    assert_eq!(v["rows"].as_array().unwrap().len(), 2, "EfI and spillover-aware rows");
    assert!(
        err.contains("dwt: Table 2 cells"),
        "progress stays on stderr with --json"
    );
}

#[test]
fn each_command_writes_its_own_folder() {
    let d = tempfile::tempdir().unwrap();
    let (p, _) = ok(&dwt_in(d.path(), &["place", "paper-plate", "--json"]));
    let (l, _) = ok(&dwt_in(d.path(), &["loop", "paper-plate", "--json"]));
    let p: serde_json::Value = serde_json::from_str(&p).unwrap();
    let l: serde_json::Value = serde_json::from_str(&l).unwrap();
    assert_eq!(p["output_dir"], "dwt-out/paper-plate/place");
    assert_eq!(l["output_dir"], "dwt-out/paper-plate/loop");
    let case = d.path().join("dwt-out/paper-plate");
    assert!(case.join("place/placement.png").is_file() && case.join("loop/loop.json").is_file());
    // nothing at the case level, where two commands' files would meet
    let loose: Vec<_> = std::fs::read_dir(&case)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.path().is_file())
        .collect();
    assert!(loose.is_empty(), "{loose:?}");
}

fn place_nodes(args: &[&str]) -> Vec<u64> {
    let d = tempfile::tempdir().unwrap();
    let mut a = vec![
        "place",
        "paper-plate",
        "--json",
        "--no-plots",
        "-o",
        d.path().to_str().unwrap(),
    ];
    a.extend(args);
    let (out, _) = ok(&dwt_in(d.path(), &a));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["node_id"].as_u64().unwrap())
        .collect()
}

fn loop_nodes(args: &[&str]) -> Vec<u64> {
    let d = tempfile::tempdir().unwrap();
    let mut a = vec!["loop", "paper-plate", "--json", "-o", d.path().to_str().unwrap()];
    a.extend(args);
    let (out, _) = ok(&dwt_in(d.path(), &a));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_u64().unwrap())
        .collect()
}

#[test]
fn place_follows_the_case_loop_section_as_loop_does() {
    // [loop] nodes: the points by hand
    let mut by_hand = place_nodes(&["--set", "loop.nodes=[21, 60, 92]"]);
    by_hand.sort();
    assert_eq!(by_hand, [21, 60, 92]);
    // [loop] points: the same EfI set `dwt loop` uses for that case
    let three = place_nodes(&["--set", "loop.points=3"]);
    assert_eq!(three.len(), 3);
    assert_eq!(three, loop_nodes(&["--set", "loop.points=3"]));
    // a --points flag wins over the case's nodes in both commands
    let two = place_nodes(&["--set", "loop.nodes=[21, 60, 92]", "--points", "2"]);
    assert_eq!(two, place_nodes(&["--points", "2"]));
    assert_eq!(two, loop_nodes(&["--set", "loop.nodes=[21, 60, 92]", "--points", "2"]));
}

#[test]
fn a_divergence_that_does_not_occur_is_none_and_null() {
    let d = tempfile::tempdir().unwrap();
    let o = d.path().to_str().unwrap();
    // the paper plate's reference divergence is at 2116 m/s (`dwt flutter`), far above any loop speed;
    // K⁻¹ Q_dwt(0) of 4 points has only round-off eigenvalues of that sign: no divergence
    let (out, _) = ok(&dwt_in(d.path(), &["loop", "paper-plate", "--json", "-o", o]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["divergence_speed_m_s"].is_null(), "{}", v["divergence_speed_m_s"]);
    assert_eq!(v["first_instability"], "flutter");
    let (out, _) = ok(&dwt_in(d.path(), &["loop", "paper-plate", "-o", o]));
    assert!(out.contains("loop static divergence: none"), "{out}");
    // a divergence that exists is still found: the experimental plate's loop, above its flutter speed
    let (out, _) = ok(&dwt_in(d.path(), &["loop", "experimental-plate", "--json", "-o", o]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let div = v["divergence_speed_m_s"].as_f64().unwrap();
    let flutter = v["flutter_speed_m_s"].as_f64().unwrap();
    assert!(div.is_finite() && div > flutter && div < 1e4, "{div} {flutter}");
}

#[test]
fn negative_delays_are_refused_by_name_without_a_clap_tip() {
    let d = tempfile::tempdir().unwrap();
    let o = d.path().to_str().unwrap();
    for args in [
        vec!["loop", "paper-plate", "--delay-ms", "-1", "-o", o],
        vec!["study", "delay", "paper-plate", "--delay-ms", "0,-1", "-o", o],
    ] {
        let out = dwt_in(d.path(), &args);
        let err = text(&out.stderr);
        assert!(!out.status.success());
        assert!(err.contains("--delay-ms -1") && err.contains(">= 0"), "{err}");
        assert!(!err.contains("-- -1") && !err.contains("tip:"), "{err}");
    }
}

#[test]
fn more_points_than_modes_gets_a_remark() {
    let d = tempfile::tempdir().unwrap();
    let o = d.path().to_str().unwrap();
    let (check, _) = ok(&dwt_in(d.path(), &["check", "paper-plate", "--json"]));
    let n_modes = serde_json::from_str::<serde_json::Value>(&check).unwrap()["n_modes"]
        .as_u64()
        .unwrap();
    let j = (n_modes + 5).to_string();
    let out = dwt_in(
        d.path(),
        &["place", "paper-plate", "--points", &j, "--json", "--no-plots", "-o", o],
    );
    let (stdout, err) = ok(&out);
    let remark = format!("points = {j}: more points than the {n_modes} modes");
    assert!(err.contains(&remark), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(v["warnings"][0].as_str().unwrap().starts_with(&remark));
    // as many points as modes: no remark
    let (_, err) = ok(&dwt_in(
        d.path(),
        &[
            "place",
            "paper-plate",
            "--points",
            &n_modes.to_string(),
            "--no-plots",
            "-o",
            o,
        ],
    ));
    assert!(!err.contains("more points than"), "{err}");
}

#[test]
fn a_kilometre_span_is_warned_by_name_and_its_singular_stiffness_not_blamed_on_the_constraints_alone() {
    let d = tempfile::tempdir().unwrap();
    let case = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/corpus/rect-plate.toml");
    let out = dwt_in(
        d.path(),
        &["check", case, "--set", "fe.trapezoid_plates[1].span_m=1000"],
    );
    let err = text(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("span_m = 1000: outside"), "{err}");
    assert!(err.contains("longer than thick") && err.contains("metres"), "{err}");
    // no Rust debug text
    assert!(!err.contains("Some(") && !err.contains(" { "), "{err}");
}
