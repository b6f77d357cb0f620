//! Every unit of every checked-in model description (modelDescription/**/*.xml) carries the SI exponents of
//! its dimension (FMI 2.0 §2.2.2: an empty <BaseUnit/> declares a unit dimensionless). The expected
//! exponents are derived here from the definitions of the derived units (N = kg m/s², V = W/A, ...), not
//! copied from src/fmi/units.rs; every variable's unit must be one of the declared units.

use quick_xml::events::Event;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Exponents of (kg, m, s, A).
type Dim = [i32; 4];

const KG: Dim = [1, 0, 0, 0];
const M: Dim = [0, 1, 0, 0];
const S: Dim = [0, 0, 1, 0];
const A: Dim = [0, 0, 0, 1];
const ONE: Dim = [0, 0, 0, 0];

fn mul(a: Dim, b: Dim) -> Dim {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

fn div(a: Dim, b: Dim) -> Dim {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

fn pow(a: Dim, n: i32) -> Dim {
    [a[0] * n, a[1] * n, a[2] * n, a[3] * n]
}

/// The SI dimension of each unit symbol the FMUs may use, from the definitions of the derived units.
fn si_dimensions() -> BTreeMap<&'static str, Dim> {
    let newton = div(mul(KG, M), pow(S, 2)); // F = m a
    let watt = div(mul(newton, M), S); // P = F v
    let volt = div(watt, A); // P = U I
    let ohm = div(volt, A); // U = R I
    let henry = mul(ohm, S); // U = L dI/dt
    BTreeMap::from([
        ("1", ONE),
        ("s", S),
        ("m", M),
        ("kg", KG),
        ("A", A),
        ("m/s", div(M, S)),
        ("m/s2", div(M, pow(S, 2))),
        ("kg/m3", div(KG, pow(M, 3))),
        ("Hz", div(ONE, S)),
        ("1/s", div(ONE, S)),
        ("N", newton),
        ("N/m", div(newton, M)),
        ("N.s/m", div(mul(newton, S), M)),
        ("N/A", div(newton, A)),
        ("V", volt),
        ("Ohm", ohm),
        ("H", henry),
    ])
}

fn model_descriptions(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            model_descriptions(&p, out);
        } else if p.extension().is_some_and(|e| e == "xml") {
            out.push(p);
        }
    }
}

/// The declared units with their BaseUnit exponents (absent = 0), and every variable's unit attribute.
fn units_of(xml: &str) -> (BTreeMap<String, Dim>, Vec<String>) {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut declared = BTreeMap::new();
    let mut used = Vec::new();
    let mut unit: Option<String> = None;
    loop {
        match reader.read_event().unwrap() {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) => {
                let attr = |name: &[u8]| {
                    e.attributes()
                        .map(|a| a.unwrap())
                        .find(|a| a.key.as_ref() == name)
                        .map(|a| a.unescape_value().unwrap().into_owned())
                };
                match e.name().as_ref() {
                    b"Unit" => unit = attr(b"name"),
                    b"BaseUnit" => {
                        let name = unit.clone().expect("BaseUnit inside a Unit");
                        let exp = |k: &[u8]| attr(k).map_or(0, |v| v.parse::<i32>().unwrap());
                        for other in [&b"K"[..], b"mol", b"cd", b"rad"] {
                            assert_eq!(exp(other), 0, "{name}: unexpected exponent");
                        }
                        declared.insert(name, [exp(b"kg"), exp(b"m"), exp(b"s"), exp(b"A")]);
                    }
                    b"Real" => used.extend(attr(b"unit")),
                    _ => {}
                }
            }
            _ => {}
        }
    }
    (declared, used)
}

#[test]
fn every_unit_of_every_checked_in_model_description_has_its_si_exponents() {
    let mut files = Vec::new();
    model_descriptions(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription"),
        &mut files,
    );
    assert!(files.len() >= 9, "DwtRig.xml and the two families: {files:?}");
    let si = si_dimensions();
    let mut seen = std::collections::BTreeSet::new();
    for f in &files {
        let xml = std::fs::read_to_string(f).unwrap();
        let (declared, used) = units_of(&xml);
        assert!(!declared.is_empty(), "{}: no UnitDefinitions", f.display());
        for (name, exp) in &declared {
            let want = si
                .get(name.as_str())
                .unwrap_or_else(|| panic!("{}: unit {name} not in the SI table", f.display()));
            assert_eq!(exp, want, "{}: unit {name}", f.display());
            seen.insert(name.clone());
        }
        for u in &used {
            assert!(
                declared.contains_key(u),
                "{}: unit {u} used but not declared",
                f.display()
            );
        }
    }
    // the units the issue found written dimensionless are among those checked
    for u in ["kg/m3", "Hz", "1/s"] {
        assert!(seen.contains(u), "{u} appears in no model description");
    }
}
