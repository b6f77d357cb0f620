//! Every number the README quotes from a `dwt` command equals what that command prints: each check
//! names the README text (which must be there verbatim), runs the command and reads the printed number
//! after a marker, rounded to the decimals the README quotes.

use std::process::Command;

const README: &str = include_str!("../../README.md");

/// A number the README quotes: `readme` is the README's text holding `number`; the command prints it as
/// the `nth` number after `marker`.
struct Quote {
    readme: &'static str,
    number: &'static str,
    marker: &'static str,
    nth: usize,
}

const fn q(readme: &'static str, number: &'static str, marker: &'static str, nth: usize) -> Quote {
    Quote {
        readme,
        number,
        marker,
        nth,
    }
}

/// stdout and stderr of a successful `dwt ARGS -o TMP`.
fn dwt_out_err(args: &[&str]) -> (String, String) {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dwt"))
        .args(args)
        .args(["-o", dir.path().to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "dwt {args:?}: {err}");
    (String::from_utf8(out.stdout).unwrap(), err)
}

fn dwt(args: &[&str]) -> String {
    dwt_out_err(args).0
}

/// The numbers in `text` in order: maximal runs of digits, signs, points and exponents that parse.
fn numbers(text: &str) -> Vec<&str> {
    let is_num = |c: char| c.is_ascii_digit() || "+-.e".contains(c);
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices().chain(std::iter::once((text.len(), ' '))) {
        match (start, is_num(c)) {
            (None, true) => start = Some(i),
            (Some(s), false) => {
                let t = text[s..i].trim_end_matches(['.', '-', 'e']);
                if t.chars().any(|c| c.is_ascii_digit()) && t.parse::<f64>().is_ok() {
                    out.push(t);
                }
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// `printed` rounded as `quoted` is written (its decimals, its explicit sign).
fn as_quoted(printed: &str, quoted: &str) -> String {
    let v: f64 = printed.parse().unwrap();
    let d = quoted.split_once('.').map_or(0, |(_, f)| f.len());
    if quoted.starts_with('+') {
        format!("{v:+.d$}")
    } else {
        format!("{v:.d$}")
    }
}

fn check(args: &[&str], quotes: &[Quote]) {
    let out = dwt(args);
    for x in quotes {
        assert!(README.contains(x.readme), "README no longer says {:?}", x.readme);
        assert!(x.readme.contains(x.number), "{:?} does not hold {}", x.readme, x.number);
        let at = out
            .find(x.marker)
            .unwrap_or_else(|| panic!("dwt {args:?} printed no {:?}:\n{out}", x.marker));
        let after = &out[at + x.marker.len()..];
        let printed = numbers(after)[x.nth];
        assert_eq!(
            as_quoted(printed, x.number),
            x.number,
            "README quotes {} ({:?}) but dwt {args:?} prints {printed}",
            x.number,
            x.readme
        );
    }
}

#[test]
fn number_reader_reads_signs_decimals_and_exponents() {
    assert_eq!(
        numbers("a (seed 1): 209.965 m/s, error +3.035 %, 1.2e-11."),
        ["1", "209.965", "+3.035", "1.2e-11"]
    );
    assert_eq!(as_quoted("0.271218", "0.2712"), "0.2712");
    assert_eq!(as_quoted("3.0349", "+3.035"), "+3.035");
}

#[test]
fn tutorial_modes() {
    let r = "# 8 modes: 8.92, 14.87, 31.42 Hz";
    check(
        &["modes", "experimental-plate", "--no-plots"],
        &[
            q(r, "8", "experimental-plate: ", 0),
            q(r, "8.92", "mode  1:", 0),
            q(r, "14.87", "mode  2:", 0),
            q(r, "31.42", "mode  3:", 0),
        ],
    );
}

#[test]
fn tutorial_flutter() {
    let r = "# p-k at M 0.6: flutter at 203.78 m/s, 10.405 Hz (mode 2 on mode 1)";
    check(
        &["flutter", "experimental-plate", "--no-plots"],
        &[
            q(r, "0.6", "pk M ", 0),
            q(r, "203.78", "pk M 0.6: flutter at", 0),
            q(r, "10.405", "pk M 0.6: flutter at", 1),
            q(r, "2", "branch of mode", 0),
            q(r, "1", "coalescing with the branch of mode", 0),
        ],
    );
}

#[test]
fn tutorial_place_uses_the_case_nodes_and_efi_on_request() {
    let r = "# the case's [loop] nodes = [44, 48]";
    check(
        &["place", "experimental-plate", "--no-plots"],
        &[q(r, "44", "P1", 0), q(r, "48", "P2", 0)],
    );
    let r = "# EfI alone would pick nodes 54 and 46";
    check(
        &["place", "experimental-plate", "--points", "2", "--no-plots"],
        &[q(r, "54", "P1", 0), q(r, "46", "P2", 0)],
    );
}

#[test]
fn tutorial_loop_frequency() {
    let r = "# DWT, ideal exciters: 209.965 m/s (+3.035 %)";
    check(
        &["loop", "experimental-plate"],
        &[q(r, "209.965", "(seed 1):", 0), q(r, "+3.035", "error", 0)],
    );
}

#[test]
fn tutorial_loop_time_and_eigen_controlled() {
    let r = "# 10 kHz loop with H∞ exciters: 209.184 m/s";
    check(
        &[
            "loop",
            "experimental-plate",
            "--method",
            "time",
            "--actuation",
            "controlled",
        ],
        &[q(r, "209.184", "(seed 1):", 0)],
    );
    let r = "(211.185 m/s, `dwt loop experimental-plate --method eigen --actuation controlled`)";
    check(
        &[
            "loop",
            "experimental-plate",
            "--method",
            "eigen",
            "--actuation",
            "controlled",
        ],
        &[q(r, "211.185", "(seed 1):", 0)],
    );
}

#[test]
fn controller_sampled_and_continuous_norms() {
    let achieved = "achieved ‖[W_P S; W_U KS; W_G T]‖∞ =";
    let r = "0.1036 vs 0.1025 (4 exciters, `dwt controller paper-plate`)";
    check(
        &["controller", "paper-plate"],
        &[q(r, "0.1036", "(continuous),", 0), q(r, "0.1025", achieved, 0)],
    );
    let r = "0.2712 vs 0.2711 (experimental plate, `dwt controller experimental-plate`)";
    check(
        &["controller", "experimental-plate"],
        &[q(r, "0.2712", "(continuous),", 0), q(r, "0.2711", achieved, 0)],
    );
}

#[test]
fn goland_wing_strip_theory() {
    let r = "theory (`dwt flutter goland-wing`): 136.94 m/s, 11.129 Hz (69.93 rad/s) by p-k and k, 136.74 m/s by the";
    let d = "static divergence 251.9 m/s";
    check(
        &["flutter", "goland-wing", "--no-plots"],
        &[
            q(r, "136.94", "pk M 0: flutter at", 0),
            q(r, "11.129", "pk M 0: flutter at", 1),
            q(r, "136.74", "state_space M 0: flutter at", 0),
            q(d, "251.9", "static divergence at", 0),
        ],
    );
}

#[test]
fn tracking_and_sensitivity() {
    let json = |args: &[&str]| -> serde_json::Value { serde_json::from_str(&dwt(args)).unwrap() };
    let worst = |v: &serde_json::Value| {
        let a = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap());
        format!("{:.2}", 100.0 * a.fold(0.0f64, f64::max))
    };
    let t = json(&["study", "tracking", "paper-plate", "--json"]);
    let r = format!(
        "worst amplitude error {} %, worst leakage into\n  the other channels {} %",
        worst(&t["worst_amplitude_error"]),
        worst(&t["worst_leakage"])
    );
    assert!(README.contains(&r), "README should say {r:?}");
    let s = json(&["study", "sensitivity", "paper-plate", "--json"]);
    let ranking: Vec<&str> = s["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    let r = format!("ranking {}, as in the paper's Fig. 12", ranking.join(", "));
    assert!(README.contains(&r), "README should say {r:?}");
}

#[test]
fn demo_headline() {
    let (out, err) = dwt_out_err(&["demo", "paper-plate", "--seeds", "1"]);
    // stderr is a pipe: the demo's stages show as one line each (tests/it/cli_ux.rs has the studies)
    for stage in ["dwt: reference flutter", "dwt: DWT truth", "dwt: point placement"] {
        assert!(err.contains(stage), "no {stage:?} in:\n{err}");
    }
    let line = out.lines().next().unwrap();
    let quoted = README
        .lines()
        .find(|l| l.starts_with("paper-plate: reference flutter"))
        .expect("README quotes the demo's first line");
    assert_eq!(line, quoted);
}

#[test]
fn flutter_test_campaign_worked_example() {
    let r = "predicted flutter speed 262.01 m/s, 95 % interval [252.06, 271.90] m/s; the loop's eigenvalues (as sampled): 263.50 m/s (error -0.57 %)";
    let n = "next safe speed 226.85 m/s; 8 test points done";
    check(
        &[
            "test",
            "paper-plate",
            "--noise-percent",
            "5",
            "--method",
            "margin",
            "--seed",
            "1",
        ],
        &[
            q(r, "262.01", "predicted flutter speed", 0),
            q(r, "252.06", "95 % interval", 0),
            q(r, "271.90", "95 % interval", 1),
            q(r, "263.50", "(as sampled):", 0),
            q(r, "-0.57", "(error", 0),
            q(n, "226.85", "next safe speed", 0),
            q(n, "8", "next safe speed", 1),
        ],
    );
}
