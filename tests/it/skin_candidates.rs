//! Issue 19 item 4: candidate points on the lifting surface (`[loop] candidates = "surface"`, the default of
//! a stick model). On the beam-stick Goland wing (tests/data/issue14-goland-beam-spline.toml) the beam
//! nodes' tz cannot see torsion; the aero boxes' centres, their shapes through the beam spline, can.
//!
//! References: the rigid chord of a beam section (w = w_ea + (x − x_ea)·θ with θ = −r_y, the chord's slope
//! dw/dx) for analytic bending and twist fields; statics (a force at a skin point and its nodal loads Sᵀf
//! have the same resultant and moment); and the reference flutter of the same truth.

use dwt::structure::modal_model::{Component, ModalModel};
use nalgebra::DVector;
use std::process::Command;

const BEAM_CASE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/issue14-goland-beam-spline.toml"
);
/// The elastic axis of the stick wing (x, m) and its length (m).
const X_EA: f64 = 0.603504;
const SPAN: f64 = 6.096;

fn beam_model() -> (dwt::case::LoadedCase, ModalModel) {
    let lc = dwt::case::load(BEAM_CASE, &[]).unwrap();
    let modal = dwt::pipeline::modal_model(&lc).unwrap();
    (lc, modal)
}

fn surface(lc: &dwt::case::LoadedCase, modal: &ModalModel) -> dwt::placement::Candidates {
    let a = lc.aero_section().unwrap();
    dwt::placement::Candidates::on_surface(modal, &a.surfaces, a.symmetry).unwrap()
}

/// The cantilever's cubic bending (tip load) with its slope r_x = dw/dy and a linear twist r_y = 0.01 y:
/// the beam spline is exact for both, so every box centre must sit on the rigid chord of its section.
#[test]
fn surface_shapes_are_the_rigid_chord_of_the_beam_section() {
    let (lc, mut modal) = beam_model();
    let (tz, rx, ry) = (
        modal.component_index(Component::Tz).unwrap(),
        modal.component_index(Component::Rx).unwrap(),
        modal.component_index(Component::Ry).unwrap(),
    );
    let w_ea = |y: f64| y * y * (3.0 * SPAN - y) / 6.0 * 1e-3;
    let slope = |y: f64| y * (2.0 * SPAN - y) / 2.0 * 1e-3;
    let twist = |y: f64| 0.01 * y;
    // mode 1: bending and twist; mode 2: rigid plunge 0.02 and pitch r_y = −0.003
    for (n, node) in modal.nodes.clone().iter().enumerate() {
        let s = &mut modal.modes[0].shape[n];
        s.iter_mut().for_each(|v| *v = 0.0);
        (s[tz], s[rx], s[ry]) = (w_ea(node.y_m), slope(node.y_m), twist(node.y_m));
        let s = &mut modal.modes[1].shape[n];
        s.iter_mut().for_each(|v| *v = 0.0);
        (s[tz], s[ry]) = (0.02, -0.003);
    }
    let c = surface(&lc, &modal);
    // 10 chordwise x 24 spanwise boxes, none at the clamped root
    assert_eq!(c.len(), 240);
    assert_eq!((c.node_ids[0], c.node_ids[239]), (100_001, 100_240));
    for (r, p) in c.coordinates_m.iter().enumerate() {
        let (x, y) = (p[0], p[1]);
        let bend = w_ea(y) + (x - X_EA) * -twist(y);
        let rigid = 0.02 + (x - X_EA) * 0.003;
        assert!(
            (c.phi[(r, 0)] - bend).abs() < 1e-15,
            "point {}: {} vs {bend}",
            c.node_ids[r],
            c.phi[(r, 0)]
        );
        assert!(
            (c.phi[(r, 1)] - rigid).abs() < 1e-15,
            "point {}: {} vs {rigid}",
            c.node_ids[r],
            c.phi[(r, 1)]
        );
    }
}

/// Forces at the skin points go to the structure by the transpose of the displacement spline: the same
/// virtual work in every FE mode, fᵀ Φ_skin q = (Sᵀf)ᵀ Φ q, and (statics) the same resultant and moment
/// about the root's elastic axis.
#[test]
fn skin_forces_map_back_with_the_same_work_and_statics() {
    let (lc, modal) = beam_model();
    let c = surface(&lc, &modal);
    let n = modal.n_modes();
    // the nodal 6-DOF shapes the aero stage splines (tx ty tz rx ry rz per node)
    let phi = dwt::aero::model::nodal_dofs(&modal, n).unwrap();
    let f = DVector::from_fn(c.len(), |i, _| ((i as f64 * 0.731).sin() + 0.3) * 100.0);
    let q = DVector::from_fn(n, |i, _| 1.0 / (1.0 + i as f64));
    let nodal = c.forces_to_structure(&f).expect("surface points carry their spline");
    let (skin_work, structure_work) = (f.dot(&(&c.phi * &q)), nodal.dot(&(&phi * &q)));
    assert!(
        (skin_work - structure_work).abs() <= 1e-12 * skin_work.abs(),
        "{skin_work} vs {structure_work}"
    );
    // statics: Σ F_z, and moments about (X_EA, 0, 0) of the point forces and of the nodal forces + moments
    let (mut fz, mut mx, mut my) = (0.0, 0.0, 0.0);
    for (k, node) in modal.nodes.iter().enumerate() {
        let l = |d: usize| nodal[6 * k + d];
        fz += l(2);
        mx += node.y_m * l(2) + l(3);
        my += -(node.x_m - X_EA) * l(2) + l(4);
    }
    let (mut fz0, mut mx0, mut my0) = (0.0, 0.0, 0.0);
    for (r, p) in c.coordinates_m.iter().enumerate() {
        fz0 += f[r];
        mx0 += p[1] * f[r];
        my0 += -(p[0] - X_EA) * f[r];
    }
    for (a, b) in [(fz, fz0), (mx, mx0), (my, my0)] {
        assert!((a - b).abs() < 1e-9 * fz0.abs(), "{a} vs {b}");
    }
    // a structure candidate set has no spline to map through
    let s = dwt::placement::Candidates::out_of_plane(&modal, None).unwrap();
    assert!(s.forces_to_structure(&DVector::zeros(s.len())).is_none());
}

fn dwt(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dwt")).args(args).output().unwrap()
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let o = dwt(args);
    assert!(
        o.status.success(),
        "dwt {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The stick wing's default 4-point loop runs on surface points and agrees with the reference flutter of
/// the same 8-mode truth: measured −3.27 % (eigen) and −3.32 % (frequency), the 4-mode aero model's
/// truncation, as the arm model examples/cases/goland-wing.toml has it (−3.39 %). Frequency and eigen
/// agree within 0.06 %. On the beam nodes the same 4 points are ill-conditioned (cond 3.1e4).
#[test]
fn stick_wing_loop_on_surface_points_agrees_with_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let j = json_of(&["loop", BEAM_CASE, "--method", "eigen", "--json", "-o", out]);
    let points: Vec<u64> = j["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert_eq!(points.len(), 4);
    assert!(points.iter().all(|&p| p > 100_000), "surface points: {points:?}");
    let cond = j["cond_phi_hat"].as_f64().unwrap();
    assert!(cond < 10.0, "cond(Φ̂_j) = {cond}");
    let v_ref = j["reference_speed_m_s"].as_f64().unwrap();
    let (v_eig, v_freq) = (
        j["eigen_speed_m_s"].as_f64().expect("an eigen flutter speed"),
        j["frequency_domain_speed_m_s"]
            .as_f64()
            .expect("a frequency-domain flutter speed"),
    );
    assert!(
        (v_eig / v_freq - 1.0).abs() < 0.01,
        "eigen {v_eig} vs frequency {v_freq} m/s"
    );
    for v in [v_eig, v_freq] {
        let e = 100.0 * (v / v_ref - 1.0);
        assert!(
            (-4.0..-2.5).contains(&e),
            "{v} m/s against the reference {v_ref}: {e:+.3} %"
        );
    }
    assert_eq!(j["first_instability"], "flutter");
    // the beam nodes' tz: the same EfI gives a near-singular Φ_j (no torsion seen)
    let p = json_of(&[
        "place",
        BEAM_CASE,
        "--json",
        "--no-plots",
        "-o",
        out,
        "--set",
        "loop.candidates=\"structure\"",
    ]);
    assert!(p["cond_phi_j"].as_f64().unwrap() > 1e3, "{}", p["cond_phi_j"]);
}

/// The key is checked: a bad value and a structure node on the surface are named.
#[test]
fn candidates_key_and_surface_ids_are_checked() {
    let o = dwt(&["check", BEAM_CASE, "--set", "loop.candidates=\"skin\""]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("loop.candidates") && e.contains("skin"),
        "{e}"
    );
    let o = dwt(&["check", BEAM_CASE, "--set", "loop.nodes=[100005, 5]"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("loop.nodes[2] = 5") && e.contains("surface point"),
        "{e}"
    );
}
