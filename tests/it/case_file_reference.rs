//! docs/case-file.md must document every key a case file can hold, and nothing that is not one.
//!
//! The keys come from the serde structs themselves: every built-in case is loaded (defaults
//! filled in) and serialised to JSON, where an absent optional key is `null` and so still named;
//! the `[control]` and `[study]` sections are added as the case reads them (their defaults), and a
//! "kitchen-sink" case, parsed into `dwt::case::Case` with its unknown-key check, reaches the list
//! entries and optional tables no built-in case has (laminates, springs, thickness tables, flutter
//! conditions, weight fields, ...). Serialising an entry writes all of its fields, so one entry of
//! each list is enough.
//!
//! The doc is read the way a reader reads it: a heading names one or more sections in backticks
//! (`[loop]`, `[[fe.materials]]`), and the table rows under it name keys in their first cell.

use std::collections::BTreeSet;

const DOC: &str = include_str!("../../docs/case-file.md");

/// Every list entry and optional table a case can hold, each once (the values need only parse).
const KITCHEN_SINK: &str = r#"
[case]
name = "kitchen-sink"
[structure]
modal_model = "paper-plate"

[control.w_p]
kind = "butterworth_bandpass"
gain = 10.0
order = 8
band_hz = [5.0, 20.0]
centre_hz = 12.0
num = [1.0]
den = [1.0, 1.0]

# the weight fields are skipped when unset, so every weight sets them all
[control.w_u]
kind = "constant"
gain = 0.05
order = 2
band_hz = [1.0, 2.0]
centre_hz = 1.5
num = [1.0]
den = [1.0, 1.0]

[control.w_g]
kind = "constant"
gain = 0.1
order = 2
band_hz = [1.0, 2.0]
centre_hz = 1.5
num = [1.0]
den = [1.0, 1.0]

[[control.channels]]
w_p = { kind = "constant", gain = 1.0, order = 2, band_hz = [1.0, 2.0], centre_hz = 1.5, num = [1.0], den = [1.0, 1.0] }
w_u = { kind = "constant", gain = 1.0, order = 2, band_hz = [1.0, 2.0], centre_hz = 1.5, num = [1.0], den = [1.0, 1.0] }
w_g = { kind = "constant", gain = 1.0, order = 2, band_hz = [1.0, 2.0], centre_hz = 1.5, num = [1.0], den = [1.0, 1.0] }

[study.tracking]
[study.sensitivity]

[[exciters]]
node = 1

[aero]
reference_chord_m = 1.0
mach = [0.5]
reduced_frequencies = [0.0, 0.1]
[[aero.surfaces]]
root_chord_m = 1.0
tip_chord_m = 1.0
span_m = 1.0
n_chord = 2
n_span = 2
beam_spline = { nodes = [1, 2], axis_direction = [0.0, 1.0, 0.0] }

[flutter]
velocity_range_m_s = [1.0, 2.0]
[[flutter.conditions]]
mach = 0.5
density_kg_m3 = 1.2

[fe]
[[fe.materials]]
name = "al"
youngs_modulus_pa = 71e9
poisson_ratio = 0.33
density_kg_m3 = 2700.0
[[fe.orthotropic_materials]]
name = "cfrp"
e1_pa = 1.4e11
e2_pa = 1e10
nu12 = 0.3
g12_pa = 5e9
g13_pa = 5e9
g23_pa = 3e9
density_kg_m3 = 1600.0
[[fe.laminates]]
name = "lam"
plies = [{ material = "cfrp", thickness_m = 0.001, angle_deg = 45.0 }]
[[fe.beam_sections]]
name = "b"
ea_n = 1.0
ei_y_n_m2 = 1.0
ei_z_n_m2 = 1.0
gj_n_m2 = 1.0
mass_per_length_kg_m = 1.0
[[fe.trapezoid_plates]]
root_chord_m = 1.0
tip_chord_m = 1.0
span_m = 1.0
material = "al"
elements_chordwise = 1
elements_spanwise = 1
thickness_table = { chord_fractions = [0.5], span_fractions = [0.5], thickness_m = [[0.01]] }
[[fe.rectangular_plates]]
length_x_m = 1.0
width_y_m = 1.0
material = "al"
elements_x = 1
elements_y = 1
thickness_table = { chord_fractions = [0.5], span_fractions = [0.5], thickness_m = [[0.01]] }
[[fe.nodes]]
id = 1000
x_m = 0.0
y_m = 0.0
[[fe.shells]]
nodes = [1, 2, 3]
[[fe.beam_lines]]
start_node = 1
end_node = 2
n_elements = 1
section = "b"
first_node_id = 5000
[[fe.beams]]
nodes = [1, 2]
section = "b"
[[fe.masses]]
node = 1
mass_kg = 1.0
[[fe.springs]]
node = 1
component = "tz"
stiffness = 1.0
[[fe.constraints]]
nodes = [1]
components = "123"
"#;

/// Every key path of a serialised case: tables recurse, lists of tables recurse without an
/// index (`fe.materials.density_kg_m3`), anything else (numbers, strings, lists of numbers,
/// empty lists, null) ends the path. Intermediate paths (`fe.materials`) are included.
fn collect(prefix: &str, v: &serde_json::Value, out: &mut BTreeSet<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, child) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.insert(p.clone());
                collect(&p, child, out);
            }
        }
        serde_json::Value::Array(a) if a.iter().any(|e| e.is_object()) => {
            for e in a {
                collect(prefix, e, out);
            }
        }
        _ => {}
    }
}

fn case_paths(case: &dwt::case::Case) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    collect("", &serde_json::to_value(case).expect("a case serialises"), &mut out);
    out
}

/// Every key path the structs give, from the built-in cases and the kitchen sink.
fn schema_paths() -> BTreeSet<String> {
    let mut all = BTreeSet::new();
    for b in dwt::case::builtin::CASES {
        let lc = dwt::case::load(b.name, &[]).unwrap_or_else(|e| panic!("built-in case {}: {e}", b.name));
        all.extend(case_paths(&lc.case));
        // the sections as the case reads them: present, or their defaults
        let mut extra = serde_json::Map::new();
        extra.insert("control".into(), serde_json::to_value(lc.control_section()).unwrap());
        extra.insert(
            "study".into(),
            serde_json::json!({
                "tracking": serde_json::to_value(lc.tracking_section()).unwrap(),
                "sensitivity": serde_json::to_value(lc.sensitivity_section()).unwrap(),
            }),
        );
        collect("", &serde_json::Value::Object(extra), &mut all);
    }
    let sink: dwt::case::Case =
        toml::from_str(KITCHEN_SINK).unwrap_or_else(|e| panic!("the kitchen-sink case no longer parses: {e}"));
    all.extend(case_paths(&sink));
    all
}

/// What the doc documents: the sections its headings name, and section.key for every table row
/// under them. Code blocks are skipped (their `#` comments are not headings).
struct Documented {
    sections: BTreeSet<String>,
    keys: BTreeSet<String>,
}

fn backticked(line: &str) -> Vec<&str> {
    line.split('`').skip(1).step_by(2).collect()
}

fn documented() -> Documented {
    let mut sections = BTreeSet::new();
    let mut keys = BTreeSet::new();
    let mut current: Vec<String> = Vec::new();
    let mut in_code = false;
    for line in DOC.lines() {
        let t = line.trim_start();
        if t.starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            continue;
        }
        if t.starts_with('#') {
            current = backticked(t)
                .into_iter()
                .filter(|s| s.starts_with('[') && s.ends_with(']'))
                .map(|s| s.trim_matches(|c| c == '[' || c == ']').to_string())
                .collect();
            sections.extend(current.iter().cloned());
            continue;
        }
        if t.starts_with('|') {
            let first = t.trim_start_matches('|').split('|').next().unwrap_or("").trim();
            let Some(key) = backticked(first).first().copied() else {
                continue;
            };
            for s in &current {
                keys.insert(format!("{s}.{key}"));
            }
        }
    }
    Documented { sections, keys }
}

#[test]
fn every_case_key_is_documented() {
    let doc = documented();
    assert!(
        !doc.sections.is_empty(),
        "docs/case-file.md names no sections in its headings"
    );
    let mut missing = Vec::new();
    for p in schema_paths() {
        let ok = doc.sections.contains(&p) || doc.keys.contains(&p) || DOC.contains(&format!("`{p}`"));
        if !ok {
            missing.push(format!("docs/case-file.md lacks `{p}`: document it"));
        }
    }
    assert!(missing.is_empty(), "{}", missing.join("\n"));
}

#[test]
fn every_documented_key_exists() {
    let schema = schema_paths();
    let top: BTreeSet<&str> = schema.iter().filter(|p| !p.contains('.')).map(String::as_str).collect();
    let doc = documented();
    let mut wrong = Vec::new();
    for s in &doc.sections {
        let head = s.split('.').next().unwrap_or("");
        if !top.contains(head) {
            wrong.push(format!(
                "docs/case-file.md lists section [{s}], but a case has no top-level section `{head}` (known: {top:?})"
            ));
        } else if !schema.contains(s) {
            wrong.push(format!(
                "docs/case-file.md lists section [{s}], which the case structs do not have"
            ));
        }
    }
    for k in &doc.keys {
        if !schema.contains(k) {
            wrong.push(format!(
                "docs/case-file.md documents `{k}`, which the case structs do not have"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn every_builtin_case_is_named() {
    for b in dwt::case::builtin::CASES {
        assert!(
            DOC.contains(&format!("`{}`", b.name)),
            "docs/case-file.md does not name the built-in case `{}`",
            b.name
        );
    }
}
