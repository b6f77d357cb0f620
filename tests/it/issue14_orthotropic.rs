//! Issue 14, orthotropic and laminated MITC shells (NASTRAN MAT8 / PCOMP semantics).
//!
//! - A, B, D of cross-ply, angle-ply and symmetric layups against hand-derived classical
//!   lamination theory (Jones, Mechanics of Composite Materials, §4.2-4.3), written out below.
//! - A simply supported specially orthotropic plate (one 0° ply) and a [0/90]s plate: the lowest
//!   frequencies against Navier's closed form (Jones eq 5.60),
//!   ω_mn = π² / √(ρh) · √(D11 (m/a)⁴ + 2 (D12 + 2 D66) (m/a)² (n/b)² + D22 (n/b)⁴), within 0.5 %.
//! - A swept cantilever with the material axis at 30° equals the same plate rotated (in its plane,
//!   and tilted in 3-D) with the axis given by direction only; −30° differs (the sign is seen).
//! - An unsymmetric laminate's element stiffness has exactly the six rigid-body zero modes.

use dwt::structure::fe::case_section::FeSection;
use dwt::structure::fe::elements::mitc4;
use dwt::structure::fe::elements::shell::ShellSection;
use dwt::structure::fe::laminate::{Laminate, OrthotropicMaterial, Ply};
use dwt::structure::fe::modal::{modal_analysis, ModalSettings};
use dwt::structure::fe::FeModel;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::PI;

const E1: f64 = 140e9;
const E2: f64 = 10e9;
const NU12: f64 = 0.3;
const G12: f64 = 5e9;
const G13: f64 = 5e9;
const G23: f64 = 3.5e9;
const RHO: f64 = 1600.0;

fn cfrp() -> OrthotropicMaterial {
    OrthotropicMaterial {
        name: "cfrp".into(),
        e1_pa: E1,
        e2_pa: E2,
        nu12: NU12,
        g12_pa: G12,
        g13_pa: G13,
        g23_pa: G23,
        density_kg_m3: RHO,
    }
}

/// Jones eq 2.93, by hand: (Q11, Q12, Q22, Q66).
fn q() -> (f64, f64, f64, f64) {
    let nu21 = NU12 * E2 / E1;
    let d = 1.0 - NU12 * nu21;
    (E1 / d, NU12 * E2 / d, E2 / d, G12)
}

fn laminate(angles: &[f64], t: f64) -> Laminate {
    Laminate {
        name: "l".into(),
        plies: angles
            .iter()
            .map(|&a| Ply {
                material: cfrp(),
                thickness_m: t,
                angle_deg: a,
            })
            .collect(),
    }
}

fn close(got: &Matrix3<f64>, want: [[f64; 3]; 3], scale: f64, what: &str) {
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (got[(i, j)] - want[i][j]).abs() <= 1e-12 * scale,
                "{what}[{}{}]: {} vs {}",
                i + 1,
                j + 1,
                got[(i, j)],
                want[i][j]
            );
        }
    }
}

#[test]
fn abd_of_cross_ply_angle_ply_and_symmetric_layups_is_hand_derived_clt() {
    let (q11, q12, q22, q66) = q();
    let t = 0.125e-3;
    // [0/90], 0° at the bottom (z from −t to 0), 90° on top (0 to t)
    let abd = laminate(&[0.0, 90.0], t).abd(2.0 * t, 5.0 / 6.0);
    let a = [
        [(q11 + q22) * t, 2.0 * q12 * t, 0.0],
        [2.0 * q12 * t, (q11 + q22) * t, 0.0],
        [0.0, 0.0, 2.0 * q66 * t],
    ];
    close(&abd.a, a, q11 * t, "A [0/90]");
    // B11 = ½ [Q11 (0 − t²) + Q22 (t² − 0)] = ½ (Q22 − Q11) t², B22 = −B11
    let b11 = 0.5 * (q22 - q11) * t * t;
    close(
        &abd.b,
        [[b11, 0.0, 0.0], [0.0, -b11, 0.0], [0.0, 0.0, 0.0]],
        q11 * t * t,
        "B [0/90]",
    );
    // D = ⅓ Σ Q (z_k³ − z_{k−1}³): each ply t³/3
    let d = [
        [(q11 + q22) * t.powi(3) / 3.0, 2.0 * q12 * t.powi(3) / 3.0, 0.0],
        [2.0 * q12 * t.powi(3) / 3.0, (q11 + q22) * t.powi(3) / 3.0, 0.0],
        [0.0, 0.0, 2.0 * q66 * t.powi(3) / 3.0],
    ];
    close(&abd.d, d, q11 * t.powi(3), "D [0/90]");

    // [+45/−45]: Q̄(±45) has Q̄11 = Q̄22 = (Q11 + Q22 + 2 Q12 + 4 Q66)/4, Q̄12 = (Q11 + Q22 + 2 Q12 − 4 Q66)/4,
    // Q̄66 = (Q11 + Q22 − 2 Q12)/4, Q̄16 = Q̄26 = ±(Q11 − Q22)/4
    let abd = laminate(&[45.0, -45.0], t).abd(2.0 * t, 5.0 / 6.0);
    let (s11, s12, s66, s16) = (
        (q11 + q22 + 2.0 * q12 + 4.0 * q66) / 4.0,
        (q11 + q22 + 2.0 * q12 - 4.0 * q66) / 4.0,
        (q11 + q22 - 2.0 * q12) / 4.0,
        (q11 - q22) / 4.0,
    );
    let a = [
        [2.0 * s11 * t, 2.0 * s12 * t, 0.0],
        [2.0 * s12 * t, 2.0 * s11 * t, 0.0],
        [0.0, 0.0, 2.0 * s66 * t],
    ];
    close(&abd.a, a, q11 * t, "A [45/-45]");
    // B16 = ½ [Q̄16(+45)(0 − t²) + Q̄16(−45)(t² − 0)] = −s16 t², likewise B26; the rest zero
    let b16 = -s16 * t * t;
    close(
        &abd.b,
        [[0.0, 0.0, b16], [0.0, 0.0, b16], [b16, b16, 0.0]],
        q11 * t * t,
        "B [45/-45]",
    );

    // [0/90]s = [0/90/90/0], z = −2t, −t, 0, t, 2t: D11 = (14 Q11 + 2 Q22) t³/3, D22 = (2 Q11 + 14 Q22) t³/3,
    // D12 = 16 Q12 t³/3, D66 = 16 Q66 t³/3, B = 0
    let abd = laminate(&[0.0, 90.0, 90.0, 0.0], t).abd(4.0 * t, 5.0 / 6.0);
    let t3 = t.powi(3) / 3.0;
    let d = [
        [(14.0 * q11 + 2.0 * q22) * t3, 16.0 * q12 * t3, 0.0],
        [16.0 * q12 * t3, (2.0 * q11 + 14.0 * q22) * t3, 0.0],
        [0.0, 0.0, 16.0 * q66 * t3],
    ];
    close(&abd.d, d, q11 * t.powi(3), "D [0/90]s");
    close(&abd.b, [[0.0; 3]; 3], q11 * t * t, "B [0/90]s");
    // transverse shear: k Σ Q̄s Δz, half the thickness each way
    let ks = 5.0 / 6.0 * 2.0 * t * (G13 + G23);
    assert!((abd.shear[(0, 0)] - ks).abs() < 1e-12 * ks && (abd.shear[(1, 1)] - ks).abs() < 1e-12 * ks);
    assert!((abd.mass_moments[0] - RHO * 4.0 * t).abs() < 1e-12 && abd.mass_moments[1].abs() < 1e-18);
}

const MATERIALS: &str = r#"
[[orthotropic_materials]]
name = "cfrp"
e1_pa = 140e9
e2_pa = 10e9
nu12 = 0.3
g12_pa = 5e9
g13_pa = 5e9
g23_pa = 3.5e9
density_kg_m3 = 1600.0

[[laminates]]
name = "cross-ply-s"
symmetric = true
plies = [{ material = "cfrp", thickness_m = 0.25e-3, angle_deg = 0.0 }, { material = "cfrp", thickness_m = 0.25e-3, angle_deg = 90.0 }]
"#;

fn model(text: &str) -> FeModel {
    let s: FeSection = toml::from_str(&format!("{MATERIALS}\n{text}")).unwrap();
    s.build("t", 8).unwrap().model
}

/// Simply supported (hard: w and the tangential rotation held) a × b plate, in-plane motion held.
fn ss_plate(section: &str, a: f64, b: f64, nx: usize, ny: usize) -> FeModel {
    model(&format!(
        r#"
[[rectangular_plates]]
length_x_m = {a}
width_y_m = {b}
{section}
elements_x = {nx}
elements_y = {ny}

[[constraints]]
x_m = 0.0
components = "34"
[[constraints]]
x_m = {a}
components = "34"
[[constraints]]
y_m = 0.0
components = "35"
[[constraints]]
y_m = {b}
components = "35"
[[constraints]]
node_range = [1, 100000]
components = "126"
"#
    ))
}

/// The lowest `n` Navier frequencies (rad/s) of an a × b plate with D = [D11, D12, D22, D66].
fn navier([d11, d12, d22, d66]: [f64; 4], rho_h: f64, a: f64, b: f64, n: usize) -> Vec<f64> {
    let mut w: Vec<f64> = (1..=6)
        .flat_map(|m| (1..=6).map(move |k| (m as f64, k as f64)))
        .map(|(m, k)| {
            let (x, y) = (m / a, k / b);
            PI * PI / rho_h.sqrt()
                * (d11 * x.powi(4) + 2.0 * (d12 + 2.0 * d66) * x * x * y * y + d22 * y.powi(4)).sqrt()
        })
        .collect();
    w.sort_by(|p, q| p.total_cmp(q));
    w.truncate(n);
    w
}

fn omegas(m: &FeModel, n: usize) -> Vec<f64> {
    let modes = modal_analysis(
        m,
        &ModalSettings {
            n_modes: n,
            ..Default::default()
        },
    )
    .unwrap();
    modes.omega2.iter().map(|w| w.sqrt()).collect()
}

/// The fine mesh within 0.5 % of Navier, and the Richardson extrapolation of the two meshes
/// (MITC4 converges as h²: w∞ ≈ w_fine + (w_fine − w_coarse)/3) within 0.1 %.
fn check(label: &str, coarse: &[f64], fine: &[f64], reference: &[f64]) {
    for (i, r) in reference.iter().enumerate() {
        let (wc, wf) = (coarse[i], fine[i]);
        let w_inf = wf + (wf - wc) / 3.0;
        println!(
            "{label} mode {}: FE {wc:.3} / {wf:.3} rad/s ({:+.3} % / {:+.3} %), extrapolated {:+.3} %, Navier {r:.3} rad/s",
            i + 1,
            100.0 * (wc / r - 1.0),
            100.0 * (wf / r - 1.0),
            100.0 * (w_inf / r - 1.0)
        );
        assert!(
            (wf / r - 1.0).abs() < 5e-3,
            "{label} mode {}: FE {wf} vs Navier {r}",
            i + 1
        );
        assert!(
            (w_inf / r - 1.0).abs() < 1e-3,
            "{label} mode {}: extrapolated {w_inf} vs Navier {r}",
            i + 1
        );
    }
}

#[test]
fn simply_supported_specially_orthotropic_plate_is_navier() {
    let (a, b, h): (f64, f64, f64) = (0.5, 0.4, 1.0e-3);
    let sec = format!("material = \"cfrp\"\nthickness_m = {h}");
    let (coarse, fine) = (ss_plate(&sec, a, b, 30, 24), ss_plate(&sec, a, b, 60, 48));
    let (q11, q12, q22, q66) = q();
    let c = h.powi(3) / 12.0;
    let reference = navier([q11 * c, q12 * c, q22 * c, q66 * c], RHO * h, a, b, 5);
    check("0°", &omegas(&coarse, 5), &omegas(&fine, 5), &reference);
}

#[test]
fn simply_supported_cross_ply_symmetric_plate_is_navier() {
    let (a, b, t): (f64, f64, f64) = (0.5, 0.4, 0.25e-3);
    let (coarse, fine) = (
        ss_plate("laminate = \"cross-ply-s\"", a, b, 30, 24),
        ss_plate("laminate = \"cross-ply-s\"", a, b, 60, 48),
    );
    let (q11, q12, q22, q66) = q();
    let t3 = t.powi(3) / 3.0;
    let reference = navier(
        [
            (14.0 * q11 + 2.0 * q22) * t3,
            16.0 * q12 * t3,
            (2.0 * q11 + 14.0 * q22) * t3,
            16.0 * q66 * t3,
        ],
        RHO * 4.0 * t,
        a,
        b,
        5,
    );
    check("[0/90]s", &omegas(&coarse, 5), &omegas(&fine, 5), &reference);
}

fn swept_cantilever(angle_deg: f64) -> FeModel {
    model(&format!(
        r#"
[[trapezoid_plates]]
root_chord_m = 0.4
tip_chord_m = 0.2
span_m = 0.8
le_sweep_deg = 25.0
material = "cfrp"
thickness_m = 2e-3
material_angle_deg = {angle_deg}
elements_chordwise = 6
elements_spanwise = 10

[[constraints]]
y_m = 0.0
components = "123456"
"#
    ))
}

/// The same model turned by `r` (nodes only; constraints hold by node id).
fn turned(mut m: FeModel, r: &Rotation3<f64>, axis: [f64; 3]) -> FeModel {
    for n in &mut m.nodes {
        n.xyz_m = (r * Vector3::from(n.xyz_m)).into();
    }
    for s in &mut m.shells {
        let l = s.layup.as_mut().unwrap();
        l.axis_direction = axis;
        l.angle_deg = 0.0;
    }
    m
}

#[test]
fn material_axis_at_30_degrees_is_the_mesh_rotated_by_30() {
    let reference = omegas(&swept_cantilever(30.0), 6);
    // in-plane: the plate turned by −30° about z, axis global x: the fibres sit at +30° to the plate
    let in_plane = Rotation3::from_axis_angle(&Vector3::z_axis(), -30f64.to_radians());
    let got = omegas(&turned(swept_cantilever(0.0), &in_plane, [1.0, 0.0, 0.0]), 6);
    // tilted in 3-D: the axis is the turned 30° direction, projected on each (turned) element
    let tilt =
        Rotation3::from_axis_angle(&Vector3::x_axis(), 0.7) * Rotation3::from_axis_angle(&Vector3::y_axis(), -0.4);
    let d30 = tilt * Vector3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0);
    let tilted = omegas(&turned(swept_cantilever(0.0), &tilt, d30.into()), 6);
    for i in 0..6 {
        assert!(
            (got[i] / reference[i] - 1.0).abs() < 1e-8,
            "in plane, mode {}: {} vs {}",
            i + 1,
            got[i],
            reference[i]
        );
        assert!(
            (tilted[i] / reference[i] - 1.0).abs() < 1e-8,
            "tilted, mode {}: {} vs {}",
            i + 1,
            tilted[i],
            reference[i]
        );
    }
    // the swept plate is not its own mirror image: −30° is another plate
    let minus = omegas(&swept_cantilever(-30.0), 6);
    assert!(
        (0..6).any(|i| (minus[i] / reference[i] - 1.0).abs() > 1e-2),
        "{minus:?} vs {reference:?}"
    );
}

#[test]
fn unsymmetric_laminate_element_has_six_rigid_body_modes_only() {
    let lam = laminate(&[0.0, 45.0, 90.0], 0.3e-3);
    let sec = ShellSection::laminate(&lam, 0.9e-3, [1.0, 0.2, 0.0], 30.0);
    assert!(sec.coupling.norm() > 1e-3 * sec.membrane.norm() * 0.9e-3);
    let p = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.1, 0.01, 0.0),
        Vector3::new(0.12, 0.09, 0.0),
        Vector3::new(-0.01, 0.08, 0.0),
    ];
    let em = mitc4::matrices(&p, &sec, "e").unwrap();
    assert!((&em.k - em.k.transpose()).norm() <= 1e-12 * em.k.norm());
    let mut ev: Vec<f64> = em.k.clone().symmetric_eigen().eigenvalues.iter().copied().collect();
    ev.sort_by(|a, b| a.total_cmp(b));
    let top = ev[23];
    // the drilling penalty is small but nonzero: six zeros, then everything positive
    assert!(ev[..6].iter().all(|l| l.abs() < 1e-9 * top), "{:?}", &ev[..7]);
    assert!(ev[6] > 1e-9 * top, "{:?}", &ev[..7]);
}
