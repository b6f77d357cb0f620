//! Theodorsen's closed forms as references: a high-aspect-ratio wing's midspan section tends to
//! them; strip theory reproduces them on rigid modes; the Hodges & Pierce typical section flutters
//! at U_F/(b ω_θ) = 2.184, ω_F/ω_θ = 0.649 (DESIGN.md §5).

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
