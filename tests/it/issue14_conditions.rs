//! Issue 14, "test conditions per Mach": `[[flutter.conditions]]` gives each Mach number its own
//! density (or an ISA altitude), as wind-tunnel data come, and one run solves all of them. Each
//! Mach number's result must equal a separate fixed-density run at that density; an altitude
//! gives the ISA density (geopotential 3000 m: 0.909122 kg/m³, U.S. Standard Atmosphere 1976 /
//! ICAO Doc 7488 table, where T = 268.65 K, p = 70108 Pa); old case files keep their
//! meaning; every bad entry is an error naming its key and value.

use dwt::case::{load_text, CaseSource, LoadedCase};
use dwt::flutter::{Atmosphere, DensitySpec, Method};
use dwt::pipeline::{flutter, flutter_settings};

/// The plate wing of tests/data/issue14-inplane-wing.toml at Mach 0.3 and 0.5, without its
/// `[flutter]` section.
fn wing(flutter_section: &str) -> String {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/issue14-inplane-wing.toml"
    ))
    .unwrap();
    let head = &text[..text.find("[flutter]").unwrap()];
    format!(
        "{}\n{flutter_section}",
        head.replace("mach = [0.5]", "mach = [0.3, 0.5]")
    )
}

fn load(text: &str) -> Result<LoadedCase, dwt::case::CaseError> {
    load_text(CaseSource::File("wing.toml".into()), text.to_string(), &[])
}

const SWEEP: &str = r#"[flutter]
velocity_range_m_s = [20.0, 300.0]
n_velocities = 120
methods = ["pk", "k"]
"#;

#[test]
fn one_run_solves_every_mach_at_its_own_density() {
    let text = wing(&format!(
        "{SWEEP}\n[[flutter.conditions]]\nmach = 0.3\ndensity_kg_m3 = 1.0\n\n[[flutter.conditions]]\nmach = 0.5\naltitude_m = 3000.0\n"
    ));
    let run = flutter(&load(&text).unwrap(), &|_, _, _| {}).unwrap();
    let res = &run.report.results;
    assert_eq!(res.len(), 4, "two Mach numbers × two methods");
    for (mach, rho_ref) in [(0.3, 1.0), (0.5, 0.909122)] {
        for method in [Method::Pk, Method::K] {
            let r = res.iter().find(|r| r.mach == mach && r.method == method).unwrap();
            let Atmosphere::Fixed { density_kg_m3 } = r.atmosphere else {
                panic!("{:?}", r.atmosphere)
            };
            assert!(
                (density_kg_m3 / rho_ref - 1.0).abs() < 5e-6,
                "M {mach}: {density_kg_m3}"
            );
            // the same as a separate run at that Mach number and density
            let alone = wing(&format!("{SWEEP}mach = [{mach}]\ndensity_kg_m3 = {density_kg_m3:e}\n"));
            let run1 = flutter(&load(&alone).unwrap(), &|_, _, _| {}).unwrap();
            let r1 = run1.report.results.iter().find(|r| r.method == method).unwrap();
            let (v, v1) = (
                r.flutter.as_ref().unwrap().velocity_m_s,
                r1.flutter.as_ref().unwrap().velocity_m_s,
            );
            assert!((v - v1).abs() <= 1e-9 * v1, "M {mach} {}: {v} vs {v1}", method.name());
        }
    }
    // and the two Mach numbers really were solved at different densities: the onsets differ
    let v = |m: f64| {
        res.iter()
            .find(|r| r.mach == m && r.method == Method::Pk)
            .and_then(|r| r.flutter.as_ref())
            .unwrap()
            .velocity_m_s
    };
    assert!((v(0.3) - v(0.5)).abs() > 1.0, "{} {}", v(0.3), v(0.5));
}

#[test]
fn old_case_files_keep_their_meaning() {
    let lc = load(&wing(&format!("{SWEEP}density_kg_m3 = 1.225\n"))).unwrap();
    let set = flutter_settings(&lc).unwrap();
    assert_eq!(set.density, DensitySpec::Fixed(1.225));
    assert_eq!(set.mach, vec![0.3, 0.5]);
    let lc = load(&wing(&format!("{SWEEP}atmosphere = \"matched\"\n"))).unwrap();
    assert_eq!(flutter_settings(&lc).unwrap().density, DensitySpec::Matched);
    // a condition for one Mach number, the default density for the other
    let lc = load(&wing(&format!(
        "{SWEEP}density_kg_m3 = 1.225\nmach = [0.3, 0.5]\n[[flutter.conditions]]\nmach = 0.5\ndensity_kg_m3 = 0.5\n"
    )))
    .unwrap();
    let DensitySpec::PerMach(list) = flutter_settings(&lc).unwrap().density else {
        panic!()
    };
    assert_eq!(
        list.iter().map(|c| (c.mach, c.density_kg_m3)).collect::<Vec<_>>(),
        vec![(0.3, 1.225), (0.5, 0.5)]
    );
}

#[test]
fn bad_conditions_name_the_key_and_the_value() {
    let cond = |body: &str| {
        wing(&format!(
            "{SWEEP}\n[[flutter.conditions]]\nmach = 0.3\ndensity_kg_m3 = 1.0\n\n[[flutter.conditions]]\n{body}\n"
        ))
    };
    for (body, key, value) in [
        ("mach = 0.7\ndensity_kg_m3 = 1.0", "flutter.conditions[2].mach", "0.7"),
        ("mach = 0.3\ndensity_kg_m3 = 1.0", "flutter.conditions[2].mach", "0.3"),
        (
            "mach = 0.5\ndensity_kg_m3 = -1.0",
            "flutter.conditions[2].density_kg_m3",
            "-1",
        ),
        (
            "mach = 0.5\ndensity_kg_m3 = 1.0\naltitude_m = 10.0",
            "flutter.conditions[2].density_kg_m3",
            "1",
        ),
        ("mach = 0.5", "flutter.conditions[2].density_kg_m3", "(none)"),
        (
            "mach = 0.5\naltitude_m = 20000.0",
            "flutter.conditions[2].altitude_m",
            "20000",
        ),
    ] {
        let e = load(&cond(body)).unwrap_err().to_string();
        assert!(e.contains(&format!("{key} = {value}:")), "{body}: {e}");
    }
    // a Mach number of flutter.mach without a condition, and no default density
    let e = load(&wing(&format!(
        "{SWEEP}mach = [0.3, 0.5]\n[[flutter.conditions]]\nmach = 0.3\ndensity_kg_m3 = 1.0\n"
    )))
    .unwrap_err()
    .to_string();
    assert!(e.contains("flutter.mach[2] = 0.5:"), "{e}");
    // conditions with the ISA matched point
    let e = load(&wing(&format!(
        "{SWEEP}atmosphere = \"matched\"\n[[flutter.conditions]]\nmach = 0.3\ndensity_kg_m3 = 1.0\n"
    )))
    .unwrap_err()
    .to_string();
    assert!(e.contains("flutter.atmosphere = matched:"), "{e}");
    // an unknown key in a condition
    let e = load(&cond("mach = 0.5\ndensity = 1.0")).unwrap_err().to_string();
    assert!(e.contains("density"), "{e}");
}
