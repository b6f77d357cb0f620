//! The generalised plant of the mixed-sensitivity problem (eq 18, Fig. 3).
//!
//! Inputs [w = f_ref (p); u = V (m)], outputs [z1 = W_P e (p); z2 = W_U u (m); z3 = W_G f (p);
//! v = e (p)] with f = G u and e = f_ref − f, so that with u = K v
//!   T_zw = [W_P S; W_U K S; W_G T],  S = (I + G K)⁻¹, T = G K S.
//! States [x_G; x_WP; x_WU; x_WG].

use super::ss::StateSpace;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AugmentedPlant {
    pub p: StateSpace,
    /// Disturbance inputs w (force references).
    pub n_w: usize,
    /// Control inputs u (voltages).
    pub n_u: usize,
    /// Performance outputs z = [z1; z2; z3].
    pub n_z: usize,
    /// Measurements v = e.
    pub n_y: usize,
    /// Number of plant states (the first block).
    pub n_plant_states: usize,
}

#[allow(non_snake_case)]
pub fn build(g: &StateSpace, w_p: &StateSpace, w_u: &StateSpace, w_g: &StateSpace) -> Result<AugmentedPlant, String> {
    let (p, m) = (g.n_outputs(), g.n_inputs());
    for (name, w, size) in [("W_P", w_p, p), ("W_U", w_u, m), ("W_G", w_g, p)] {
        if w.n_inputs() != size || w.n_outputs() != size {
            return Err(format!(
                "{name} is {}x{} but must be {size}x{size} to match the plant",
                w.n_outputs(),
                w.n_inputs()
            ));
        }
    }
    let (ng, np, nu, nt) = (g.n_states(), w_p.n_states(), w_u.n_states(), w_g.n_states());
    let n = ng + np + nu + nt;
    let (op, ou, ot) = (ng, ng + np, ng + np + nu);
    let (Ag, Bg, Cg, Dg) = (&g.a, &g.b, &g.c, &g.d);
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, p + m);
    let mut c = DMatrix::zeros(p + m + p + p, n);
    let mut d = DMatrix::zeros(p + m + p + p, p + m);
    // ẋ_G = A_G x_G + B_G u
    a.view_mut((0, 0), (ng, ng)).copy_from(Ag);
    b.view_mut((0, p), (ng, m)).copy_from(Bg);
    // ẋ_P = A_P x_P + B_P (w − C_G x_G − D_G u)
    a.view_mut((op, 0), (np, ng)).copy_from(&(-(&w_p.b * Cg)));
    a.view_mut((op, op), (np, np)).copy_from(&w_p.a);
    b.view_mut((op, 0), (np, p)).copy_from(&w_p.b);
    b.view_mut((op, p), (np, m)).copy_from(&(-(&w_p.b * Dg)));
    // ẋ_U = A_U x_U + B_U u
    a.view_mut((ou, ou), (nu, nu)).copy_from(&w_u.a);
    b.view_mut((ou, p), (nu, m)).copy_from(&w_u.b);
    // ẋ_T = A_T x_T + B_T (C_G x_G + D_G u)
    a.view_mut((ot, 0), (nt, ng)).copy_from(&(&w_g.b * Cg));
    a.view_mut((ot, ot), (nt, nt)).copy_from(&w_g.a);
    b.view_mut((ot, p), (nt, m)).copy_from(&(&w_g.b * Dg));
    // z1 = C_P x_P + D_P (w − C_G x_G − D_G u)
    c.view_mut((0, 0), (p, ng)).copy_from(&(-(&w_p.d * Cg)));
    c.view_mut((0, op), (p, np)).copy_from(&w_p.c);
    d.view_mut((0, 0), (p, p)).copy_from(&w_p.d);
    d.view_mut((0, p), (p, m)).copy_from(&(-(&w_p.d * Dg)));
    // z2 = C_U x_U + D_U u
    c.view_mut((p, ou), (m, nu)).copy_from(&w_u.c);
    d.view_mut((p, p), (m, m)).copy_from(&w_u.d);
    // z3 = C_T x_T + D_T (C_G x_G + D_G u)
    c.view_mut((p + m, 0), (p, ng)).copy_from(&(&w_g.d * Cg));
    c.view_mut((p + m, ot), (p, nt)).copy_from(&w_g.c);
    d.view_mut((p + m, p), (p, m)).copy_from(&(&w_g.d * Dg));
    // v = e = w − C_G x_G − D_G u
    c.view_mut((2 * p + m, 0), (p, ng)).copy_from(&(-Cg));
    d.view_mut((2 * p + m, 0), (p, p)).fill_with_identity();
    d.view_mut((2 * p + m, p), (p, m)).copy_from(&(-Dg));
    Ok(AugmentedPlant {
        p: StateSpace { a, b, c, d },
        n_w: p,
        n_u: m,
        n_z: 2 * p + m,
        n_y: p,
        n_plant_states: ng,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    #[test]
    fn closed_loop_is_the_stacked_weighted_sensitivities() {
        // Scalar G = 2/(s+1), W_P = 3/(s+0.5), W_U = 0.1, W_G = 0.2, K = 4/(s+3).
        let tf = |k: f64, p: f64| StateSpace {
            a: DMatrix::from_element(1, 1, -p),
            b: DMatrix::from_element(1, 1, 1.0),
            c: DMatrix::from_element(1, 1, k),
            d: DMatrix::zeros(1, 1),
        };
        let g = tf(2.0, 1.0);
        let wp = tf(3.0, 0.5);
        let wu = StateSpace::gain(DMatrix::from_element(1, 1, 0.1));
        let wg = StateSpace::gain(DMatrix::from_element(1, 1, 0.2));
        let k = tf(4.0, 3.0);
        let aug = build(&g, &wp, &wu, &wg).unwrap();
        let cl = aug.p.lft(&k, aug.n_w, aug.n_z).unwrap();
        let s = Complex::new(0.0, 1.3);
        let one = Complex::new(1.0, 0.0);
        let (gs, ks, wps) = (one * 2.0 / (s + 1.0), one * 4.0 / (s + 3.0), one * 3.0 / (s + 0.5));
        let sens = one / (one + gs * ks);
        let h = cl.eval(s).unwrap();
        assert!((h[(0, 0)] - wps * sens).norm() < 1e-12);
        assert!((h[(1, 0)] - ks * sens * 0.1).norm() < 1e-12);
        assert!((h[(2, 0)] - gs * ks * sens * 0.2).norm() < 1e-12);
    }
}
