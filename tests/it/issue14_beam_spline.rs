//! Issue 14, beam spline (NASTRAN SPLINE2-like): `[[aero.surfaces]] beam_spline = { nodes, axis_direction }`.
//!
//! Reference: the same Goland stick wing (tests/data/issue14-goland-beam-spline.toml, the beam line of
//! examples/cases/goland-wing.toml without its arms) with finely resolved chordwise rigid arms and the
//! plate spline, the way a stick model had to be splined before. Its wing beam is cut into r elements
//! per station: Euler-Bernoulli elements under nodal loads are exact, and the masses stay on the 21
//! stations, so the structure is the same wing; only the spline's node cloud gets finer. Flutter
//! speeds must agree within 0.1 %. At the boxes, the wired spline must reproduce rigid plunge and
//! pitch exactly (the maths' own bending and torsion checks are in src/aero/spline.rs).

use std::process::Command;

const BEAM_CASE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/issue14-goland-beam-spline.toml"
);
const CHORD: f64 = 1.8288;
const X_EA: f64 = 0.603504;
const DY: f64 = 0.3048;

/// A displacement field: (translation, rotation) at a point.
type Field<'a> = dyn Fn(nalgebra::Vector3<f64>) -> (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>) + 'a;

fn dwt(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap()
}

/// p-k flutter speed (m/s) of a case file, with extra `--set`s.
fn pk_speed(case: &str, sets: &[&str]) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap().to_string();
    let mut args = vec![
        "flutter",
        case,
        "--json",
        "-o",
        &out,
        "--no-plots",
        "--set",
        "flutter.methods=[\"pk\"]",
    ];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    let o = dwt(&args);
    assert!(
        o.status.success(),
        "dwt {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    j["results"][0]["flutter_speed_m_s"].as_f64().expect("a flutter speed")
}

/// The beam-spline case turned into an arm model: the wing beam cut into `r` elements per station,
/// and at every beam node a rigid, massless arm to the leading edge in 2c elements and to the
/// trailing edge in 4c (c = 1: the 7 chordwise nodes of examples/cases/goland-wing.toml).
fn arm_case(r: usize, c: usize) -> String {
    let text = std::fs::read_to_string(BEAM_CASE).unwrap();
    let (head, rest) = text.split_at(text.find("nodes = [").unwrap());
    let rest = &rest[rest.find("masses = [").unwrap()..];
    let mut nodes = Vec::new();
    let mut lines = Vec::new();
    for j in 0..=20usize {
        nodes.push(format!("{{ id = {}, x_m = {X_EA}, y_m = {} }}", 1 + j, DY * j as f64));
    }
    for j in 0..20usize {
        lines.push(format!(
            "{{ start_node = {}, end_node = {}, n_elements = {r}, section = \"wing\", first_node_id = {}, first_element_id = {} }}",
            1 + j,
            2 + j,
            5000 + 100 * j,
            1 + 100 * j
        ));
    }
    for k in 0..=20 * r {
        let (j, i) = (k / r, k % r);
        let station = if i == 0 { 1 + j } else { 5000 + 100 * j + i - 1 };
        let y = DY * k as f64 / r as f64;
        nodes.push(format!("{{ id = {}, x_m = 0.0, y_m = {y} }}", 20000 + k));
        nodes.push(format!("{{ id = {}, x_m = {CHORD}, y_m = {y} }}", 30000 + k));
        for (end, n, off) in [(20000 + k, 2 * c, 0), (30000 + k, 4 * c, 50)] {
            let first = 100000 + 100 * k + off;
            lines.push(format!(
                "{{ start_node = {station}, end_node = {end}, n_elements = {n}, section = \"arm\", first_node_id = {first}, first_element_id = {first} }}"
            ));
        }
    }
    let rest = rest
        .replace(
            "# Clamped root.",
            "[[fe.beam_sections]]\nname = \"arm\"\nea_n = 1.0e10\nei_y_n_m2 = 1.0e10\nei_z_n_m2 = 1.0e10\ngj_n_m2 = 1.0e10\nmass_per_length_kg_m = 0.0\n\n# Clamped root.",
        )
        .replace("node_range = [1, 1203]", "node_range = [1, 10000000]");
    let rest: String = rest
        .lines()
        .filter(|l| !l.starts_with("beam_spline"))
        .map(|l| format!("{l}\n"))
        .collect();
    format!(
        "{head}nodes = [\n    {}\n]\nbeam_lines = [\n    {}\n]\n{rest}",
        nodes.join(",\n    "),
        lines.join(",\n    ")
    )
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
#[ignore = "convergence study, prints only"]
fn arm_refinement_study() {
    let dir = tempfile::tempdir().unwrap();
    for method in ["strip", "dlm"] {
        let m = format!("aero.method={method}");
        let beam = pk_speed(BEAM_CASE, &[&m]);
        println!("{method}: beam spline {beam:.4} m/s");
        for (r, c) in [(1, 1), (1, 2), (2, 2), (2, 4), (4, 4)] {
            let f = write(&dir, &format!("arm-{r}-{c}.toml"), &arm_case(r, c));
            let v = pk_speed(&f, &[&m]);
            println!(
                "{method}: arms r {r} c {c}: {v:.4} m/s ({:+.4} %)",
                100.0 * (beam / v - 1.0)
            );
        }
    }
}

/// The stick wing with the beam spline against the arm model with the finest arms of the study
/// above (r = 2 elements per station, 13 chordwise nodes): within 0.1 % in p-k flutter speed, for
/// strip theory and the doublet lattice. The coarse arms of the example case (r = 1, 7 nodes) are
/// further off: refining the arms converges on the beam spline.
#[test]
fn beam_spline_matches_finely_resolved_rigid_arms() {
    let dir = tempfile::tempdir().unwrap();
    let fine = write(&dir, "arms-fine.toml", &arm_case(2, 4));
    let coarse = write(&dir, "arms-coarse.toml", &arm_case(1, 1));
    for method in ["strip", "dlm"] {
        let m = format!("aero.method={method}");
        let beam = pk_speed(BEAM_CASE, &[&m]);
        let (vf, vc) = (pk_speed(&fine, &[&m]), pk_speed(&coarse, &[&m]));
        let (ef, ec) = (beam / vf - 1.0, beam / vc - 1.0);
        println!(
            "{method}: beam spline {beam:.3} m/s; fine arms {vf:.3} ({:+.4} %), coarse arms {vc:.3} ({:+.4} %)",
            100.0 * ef,
            100.0 * ec
        );
        assert!(ef.abs() < 1e-3, "{method}: beam spline {beam} vs fine arms {vf} m/s");
        assert!(
            ef.abs() < ec.abs(),
            "{method}: finer arms must come closer ({vf} vs {vc})"
        );
    }
}

/// Through the case's wiring (node ids, 6 DOFs per node, box normals): rigid plunge, pitch about an
/// arbitrary axis, and the cantilever's cubic bending with linear twist land exactly on the boxes.
#[test]
fn wired_spline_is_exact_for_rigid_motion_and_beam_bending() {
    use dwt::structure::modal_model::Component;
    use nalgebra::{DMatrix, Vector3};
    let lc = dwt::case::load(BEAM_CASE, &[]).unwrap();
    let a = lc.aero_section().unwrap();
    let mut modal = dwt::pipeline::modal_model(&lc).unwrap();
    let comp: Vec<usize> = [
        Component::Tx,
        Component::Ty,
        Component::Tz,
        Component::Rx,
        Component::Ry,
        Component::Rz,
    ]
    .iter()
    .map(|c| modal.component_index(*c).expect("all six components"))
    .collect();
    let len = 20.0 * DY;
    let th = Vector3::new(0.013, -0.021, 0.007);
    let cp = Vector3::new(-0.3, 0.8, 0.2);
    let w_a = |y: f64| y * y * (3.0 * len - y) / 6.0 * 1e-3;
    let dw = |y: f64| y * (2.0 * len - y) / 2.0 * 1e-3;
    // (translation, rotation) of each field at a point
    let fields: [&Field<'_>; 3] = [
        &|_| (Vector3::new(0.2, -0.1, 0.03), Vector3::zeros()),
        &|p| (th.cross(&(p - cp)), th),
        // bending w(y) with the beam's slope rx = dw/dy, and a linear twist ry = 0.01 y (nose up)
        &|p| (Vector3::z() * w_a(p.y), Vector3::new(dw(p.y), 0.01 * p.y, 0.0)),
    ];
    for (m, f) in fields.iter().enumerate() {
        for (n, node) in modal.nodes.iter().enumerate() {
            let (u, r) = f(Vector3::new(node.x_m, node.y_m, node.z_m));
            for c in 0..3 {
                modal.modes[m].shape[n][comp[c]] = u[c];
                modal.modes[m].shape[n][comp[3 + c]] = r[c];
            }
        }
    }
    let mesh = dwt::aero::AeroMesh::new(&a.surfaces, a.symmetry).unwrap();
    let sp = dwt::aero::model::spline_for(&mesh, &modal).unwrap();
    let phi = dwt::aero::model::nodal_dofs(&modal, 3).unwrap();
    let [load, colloc, slope]: [DMatrix<f64>; 3] = sp.times_modes(&phi);
    // exact normal displacement and ∂/∂x of each field (the wing lies in z = 0, normal +z)
    let exact = |m: usize, p: [f64; 3]| -> (f64, f64) {
        let (x, y) = (p[0], p[1]);
        match m {
            0 => (0.03, 0.0),
            1 => (th.cross(&(Vector3::from(p) - cp)).z, -th.y),
            _ => (w_a(y) - 0.01 * y * (x - X_EA), -0.01 * y),
        }
    };
    for (i, b) in mesh.boxes.iter().enumerate() {
        assert!((Vector3::from(b.normal) - Vector3::z()).norm() < 1e-12);
        for m in 0..3 {
            let (wl, _) = exact(m, b.load_point);
            let (wc, sc) = exact(m, b.collocation);
            for (got, want, what) in [
                (load[(i, m)], wl, "load"),
                (colloc[(i, m)], wc, "colloc"),
                (slope[(i, m)], sc, "slope"),
            ] {
                assert!((got - want).abs() < 1e-13, "field {m} box {i} {what}: {got} vs {want}");
            }
        }
    }
}

/// Bad beam-spline input: one error line naming the key and the value, never a panic.
#[test]
fn bad_beam_spline_input_is_one_named_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(BEAM_CASE).unwrap();
    let good = "beam_spline = { nodes = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21], axis_direction = [0.0, 1.0, 0.0] }";
    assert!(text.contains(good));
    let cases = [
        (
            "beam_spline = { nodes = [1, 2, 3], axis_direction = [0.0, 0.0, 1.0] }",
            "aero.surfaces[1].beam_spline.axis_direction = [0.0, 0.0, 1.0]",
        ),
        (
            "beam_spline = { nodes = [1, 2, 3], axis_direction = [0.0, 0.0, 0.0] }",
            "aero.surfaces[1].beam_spline.axis_direction = [0.0, 0.0, 0.0]",
        ),
        (
            "beam_spline = { nodes = [1, 2, 99], axis_direction = [0.0, 1.0, 0.0] }",
            "aero.surfaces[1].beam_spline.nodes[3] = 99",
        ),
        (
            "beam_spline = { nodes = [1], axis_direction = [0.0, 1.0, 0.0] }",
            "aero.surfaces[1].beam_spline.nodes = [1]",
        ),
        (
            "beam_spline = { nodes = [1, 3, 2], axis_direction = [0.0, 1.0, 0.0] }",
            "nodes 3 and 2",
        ),
        (
            "spline_nodes = [1, 2, 3]\nbeam_spline = { nodes = [1, 2], axis_direction = [0.0, 1.0, 0.0] }",
            "aero.surfaces[1].spline_nodes = [1, 2, 3]",
        ),
        ("beam_spline = { nodes = [1, 2], axis = [0.0, 1.0, 0.0] }", "axis"),
    ];
    for (k, (line, want)) in cases.iter().enumerate() {
        let f = write(&dir, &format!("bad{k}.toml"), &text.replace(good, line));
        let o = dwt(&["aero", &f, "-o", dir.path().to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{line}: accepted");
        assert!(!err.contains("panicked"), "{line}: {err}");
        assert!(err.contains(want), "{line}: wanted {want:?} in {err}");
        println!("{line} -> {}", err.trim());
    }
    // a modal model without rotations cannot feed a beam spline
    let o = dwt(&[
        "aero",
        BEAM_CASE,
        "-o",
        dir.path().to_str().unwrap(),
        "--set",
        "fe.output_components=[\"tz\"]",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && !err.contains("panicked"), "{err}");
    assert!(
        err.contains("aero.surfaces[1].beam_spline.nodes") && err.contains("rotations"),
        "{err}"
    );
    println!("no rotations -> {}", err.trim());
}
