//! Theodorsen's closed forms as references: a high-aspect-ratio wing's midspan section tends to
//! them; strip theory reproduces them on rigid modes; the Hodges & Pierce typical section flutters
//! at U_F/(b ω_θ) = 2.184, ω_F/ω_θ = 0.649 (docs/references.md).

use dwt::aero::coefficients::rigid_pressures;
use dwt::aero::dlm::{Aic, DlmKernel};
use dwt::aero::theodorsen::{section_q, theodorsen_c};
use dwt::aero::{AeroMesh, Surface, Symmetry, C64};

/// Midspan section cl of a rectangular wing (c = 1, b = 0.5) in pitch about c/4 and in plunge
/// per unit h/b, at M = 0.
fn midspan_cl(ar: f64, k: f64, n_span: usize, n_chord: usize) -> (C64, C64) {
    let mut s = Surface::rectangle(1.0, ar, n_chord, n_span);
    s.root_le_m = [0.0, -ar / 2.0, 0.0];
    let mesh = AeroMesh::new(&[s], Symmetry::None).unwrap();
    let aic = Aic::new(&mesh, 0.0, k, 0.5, DlmKernel::Quartic).unwrap();
    let cp = rigid_pressures(&mesh, &aic, 0.5, 0.25).unwrap();
    let mid = n_span / 2; // n_span odd: the strip on y = 0
    let mut cl = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
    for j in 0..n_chord {
        let i = mid * n_chord + j;
        let dx = mesh.boxes[i].chord_m;
        cl.0 += cp[(i, 0)] * dx;
        cl.1 += cp[(i, 1)] * dx;
    }
    cl
}

/// Theodorsen cl per unit α (pitch about c/4, a = −½) and per unit h/b (plunge, h up).
fn theodorsen_cl(k: f64) -> (C64, C64) {
    let q = section_q(k, -0.5, 0.5);
    // cl = L/(q∞ c) = (Q_h· / b)/c with c = 2b = 1
    (q[(0, 1)] / 0.5, q[(0, 0)] / 0.5)
}

#[test]
fn high_aspect_ratio_midspan_tends_to_theodorsen() {
    for k in [0.1, 0.5] {
        let (tp, th) = theodorsen_cl(k);
        let mut last = f64::INFINITY;
        for (ar, ns) in [(4.0, 9), (8.0, 17), (16.0, 33), (32.0, 65)] {
            let (p, h) = midspan_cl(ar, k, ns, 8);
            let ep = (p - tp).norm() / tp.norm();
            let eh = (h - th).norm() / th.norm();
            println!(
                "k {k} AR {ar}: pitch cl {p:.4} (Theodorsen {tp:.4}, {:.2} %), plunge {h:.4} ({th:.4}, {:.2} %)",
                100.0 * ep,
                100.0 * eh
            );
            let e = ep.max(eh);
            assert!(e < last, "error must fall as AR grows: {e} after {last}");
            last = e;
        }
        assert!(last < 0.03, "AR 32 midspan within 3 % of Theodorsen, got {last}");
    }
}

#[test]
fn theodorsen_function_limits() {
    assert_eq!(theodorsen_c(0.0), C64::new(1.0, 0.0));
    let c = theodorsen_c(100.0);
    assert!((c.re - 0.5).abs() < 1e-4 && c.im.abs() < 2e-3, "{c}");
}

/// k-method on the 2-DOF typical section: [K̂ λ − M̂ − A(k)] x = 0, λ = (ω_θ/ω)² (1 + i g).
#[test]
fn typical_section_flutter_matches_hodges_pierce() {
    let (a, x_th, mu, r2, sigma) = (-0.2, 0.1, 20.0, 0.24, 0.4); // e − a = −1/10 + 1/5
                                                                 // per m b², coordinates (h/b up, α nose up): M̂ = [[1, −xθ], [−xθ, r²]], K̂ = diag(σ², r²)
    let solve = |k: f64| -> [(f64, f64); 2] {
        // A = q∞ Q / (m b² ω²) = Q/(2π b²) / (μ k²) with b = 1
        let q = section_q(k, a, 1.0) / C64::new(2.0 * std::f64::consts::PI, 0.0);
        let s = 1.0 / (mu * k * k);
        let m = [
            [C64::new(1.0, 0.0) + q[(0, 0)] * s, C64::new(-x_th, 0.0) + q[(0, 1)] * s],
            [C64::new(-x_th, 0.0) + q[(1, 0)] * s, C64::new(r2, 0.0) + q[(1, 1)] * s],
        ];
        // det(K̂ λ − m) = 0 with K̂ = diag(σ², r²)
        let (k1, k2) = (sigma * sigma, r2);
        let qa = C64::new(k1 * k2, 0.0);
        let qb = -(m[0][0] * k2 + m[1][1] * k1);
        let qc = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let disc = (qb * qb - qa * qc * 4.0).sqrt();
        let roots = [(-qb + disc) / (qa * 2.0), (-qb - disc) / (qa * 2.0)];
        roots.map(|l| (1.0 / l.re.sqrt(), l.im / l.re)) // (ω/ω_θ, g)
    };
    // the flutter branch: g crosses zero; scan k downwards (speed up)
    let mut prev: Option<(f64, [(f64, f64); 2])> = None;
    let mut found = None;
    let mut k = 2.0;
    while k > 0.05 {
        let r = solve(k);
        if let Some((kp, rp)) = prev {
            for b in 0..2 {
                // roots keep their order between neighbouring k (checked by frequency)
                let (gp, g) = (rp[b].1, r[b].1);
                if gp < 0.0 && g >= 0.0 || gp > 0.0 && g <= 0.0 {
                    let t = gp / (gp - g);
                    let kf = kp + t * (k - kp);
                    let wf = rp[b].0 + t * (r[b].0 - rp[b].0);
                    found.get_or_insert((kf, wf));
                }
            }
        }
        prev = Some((k, r));
        k *= 0.999;
    }
    let (kf, wf) = found.expect("a flutter crossing");
    let uf = wf / kf; // U/(b ω_θ) = (ω/ω_θ)/k
    println!("flutter: k {kf:.4}, ω/ω_θ {wf:.4}, U/(b ω_θ) {uf:.4}");
    assert!((uf - 2.184).abs() < 0.01, "U_F/(b ω_θ) = {uf}");
    assert!((wf - 0.649).abs() < 0.005, "ω_F/ω_θ = {wf}");
}

/// A flat rectangular beam wing (chord 1, span `span`, root at y = 0) with rigid heave (tz = 1)
/// and rigid pitch about midchord (tz = −(x − 0.5), nose up) as modes.
fn rigid_modal(span: f64) -> dwt::structure::modal_model::ModalModel {
    use dwt::structure::modal_model::{Component, ModalModel, Mode, Node};
    let mut nodes = Vec::new();
    let (mut heave, mut pitch) = (Vec::new(), Vec::new());
    for j in 0..6 {
        for i in 0..3 {
            let (x, y) = (0.5 * i as f64, span * j as f64 / 5.0);
            nodes.push(Node {
                id: (1 + i + 3 * j) as u32,
                x_m: x,
                y_m: y,
                z_m: 0.0,
            });
            heave.push(vec![1.0]);
            pitch.push(vec![-(x - 0.5)]);
        }
    }
    let mode = |f: f64, shape| Mode {
        frequency_hz: f,
        damping_ratio: 0.0,
        modal_mass_kg: 1.0,
        shape,
    };
    ModalModel {
        format: dwt::structure::modal_model::MODAL_MODEL_FORMAT.into(),
        name: "rigid".into(),
        description: String::new(),
        nodes,
        components: vec![Component::Tz],
        modes: vec![mode(1.0, heave), mode(2.0, pitch)],
    }
}

/// Strip theory on rigid modes is Theodorsen times the span; the DLM of a long wing is near it.
#[test]
fn strip_theory_is_theodorsen_on_every_strip_and_near_the_dlm_for_a_long_wing() {
    let span = 16.0;
    let modal = rigid_modal(span);
    let surf = Surface::rectangle(1.0, span, 4, 24);
    let ks = [0.0, 0.1, 0.3];
    let strip = dwt::aero::strip::gaf_set_for(
        std::slice::from_ref(&surf),
        Symmetry::None,
        0.5,
        &modal,
        2,
        &[0.0],
        &ks,
        &[1.0, 2.0],
    )
    .unwrap();
    assert_eq!(strip.method, "strip-theodorsen");
    let dlm = dwt::aero::model::dlm_solver(&[surf], Symmetry::Symmetric, DlmKernel::Quartic, 0.5, &modal, 2).unwrap();
    for (i, &k) in ks.iter().enumerate() {
        let q = strip.q_matrix(0, i);
        // modes are (h, α) with h in m, h̄ = h/b: Q_strip = span · T Q_2D T, T = diag(1/b, 1)
        let q2 = section_q(k, 0.0, 0.5);
        let t = [2.0, 1.0];
        for r in 0..2 {
            for c in 0..2 {
                let want = q2[(r, c)] * (span * t[r] * t[c]);
                assert!(
                    (q[(r, c)] - want).norm() < 1e-9 * want.norm().max(1e-3),
                    "k {k} ({r},{c}): {} vs {want}",
                    q[(r, c)]
                );
            }
        }
        // the DLM on the half-span (mirror image: AR 32) is within 10 % of strip theory in total
        // lift: lifting-line theory puts the 3-D loss near 2/AR ≈ 6 %
        let (qd, _) = dlm.q_at(0.0, k).unwrap();
        let e = (qd[(0, 1)] - q[(0, 1)]).norm() / q[(0, 1)].norm();
        println!(
            "k {k}: Q_hα DLM {:.4} strip {:.4} ({:.2} %)",
            qd[(0, 1)],
            q[(0, 1)],
            100.0 * e
        );
        assert!(e < 0.10, "{e}");
    }
}
