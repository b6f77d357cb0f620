//! Real modal (block-diagonal) form of a state space, for stepping: with A = T Λ T⁻¹, Λ made of 1 × 1 blocks
//! (real eigenvalues) and 2 × 2 blocks [[a, b], [−b, a]] (pairs a ± ib), one step costs O(n) for the
//! dynamics instead of O(n²). A 56-state H∞ controller steps about six times faster. The form is only used
//! when the eigenvector matrix T is well conditioned (no near-defective eigenvalues), and it is checked by
//! the residual ‖A T − T Λ‖; otherwise callers keep the dense form.

use super::StateSpace;
use nalgebra::{Complex, DMatrix, DVector};

/// Largest condition number of T accepted, and the largest relative residual of A T = T Λ.
const MAX_COND: f64 = 1e7;
const MAX_RESIDUAL: f64 = 1e-9;

#[derive(Debug, Clone)]
pub struct ModalForm {
    /// (first state, a, b): a 1 × 1 block when b is None, else [[a, b], [−b, a]] on states first, first + 1.
    pub blocks: Vec<(usize, f64, Option<f64>)>,
    /// T⁻¹ B, C T, D, and T (x = T ξ).
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub t: DMatrix<f64>,
    pub cond: f64,
}

/// An eigenvector of A for λ by three steps of inverse iteration at a shift next to λ, from a start vector
/// that differs per `index`: repeated eigenvalues (identical channels of a controller) then get independent
/// vectors of their eigenspace instead of the same one. Also ERA's mode shapes (`identify::era`).
pub(crate) fn eigenvector(a: &DMatrix<f64>, lambda: Complex<f64>, index: usize) -> Option<DVector<Complex<f64>>> {
    let n = a.nrows();
    let scale = a.norm().max(1e-300);
    let shift = lambda + Complex::new(1e-10 * scale, 1e-10 * scale);
    let mut m = a.map(|v| Complex::new(v, 0.0));
    for i in 0..n {
        m[(i, i)] -= shift;
    }
    let lu = m.lu();
    let mut x = DVector::from_fn(n, |i, _| {
        let h = ((i * 7919 + index * 104_729 + 13) % 1009) as f64 / 1009.0;
        let g = ((i * 6271 + index * 3571 + 7) % 997) as f64 / 997.0;
        Complex::new(h - 0.5, g - 0.5)
    });
    for _ in 0..3 {
        x = lu.solve(&x)?;
        let nx = x.norm();
        if !(nx.is_finite() && nx > 0.0) {
            return None;
        }
        x /= Complex::new(nx, 0.0);
    }
    Some(x)
}

impl ModalForm {
    /// The real modal form of `ss`, or None when A is too close to defective for a reliable one.
    pub fn new(ss: &StateSpace) -> Option<ModalForm> {
        let n = ss.n_states();
        if n == 0 {
            return None;
        }
        let mut ev = crate::linalg::eigenvalues(&ss.a, "state matrix (modal form)").ok()?;
        ev.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        let scale = ev.iter().map(|z| z.norm()).fold(0.0, f64::max).max(1e-300);
        let mut t = DMatrix::zeros(n, n);
        let mut lam = DMatrix::zeros(n, n);
        let mut blocks = Vec::new();
        let mut col = 0;
        for (idx, z) in ev.iter().enumerate() {
            if z.im < -1e-12 * scale {
                continue; // the conjugate's pair is built from the upper one
            }
            let v = eigenvector(&ss.a, *z, idx)?;
            if z.im.abs() <= 1e-12 * scale {
                // real eigenvalue: the real part of the eigenvector (rotate so it is the large part)
                let k = (0..n).max_by(|&p, &q| v[p].norm().total_cmp(&v[q].norm())).unwrap_or(0);
                let rot = v[k].conj() / v[k].norm();
                let vr = v.map(|c| (c * rot).re);
                t.set_column(col, &vr);
                lam[(col, col)] = z.re;
                blocks.push((col, z.re, None));
                col += 1;
            } else {
                if col + 2 > n {
                    return None;
                }
                t.set_column(col, &v.map(|c| c.re));
                t.set_column(col + 1, &v.map(|c| c.im));
                lam[(col, col)] = z.re;
                lam[(col, col + 1)] = z.im;
                lam[(col + 1, col)] = -z.im;
                lam[(col + 1, col + 1)] = z.re;
                blocks.push((col, z.re, Some(z.im)));
                col += 2;
            }
        }
        if col != n {
            return None;
        }
        let cond = crate::linalg::condition_number(&t, "modal basis").ok()?;
        if !(cond.is_finite() && cond < MAX_COND) {
            return None;
        }
        let res = (&ss.a * &t - &t * &lam).norm() / (ss.a.norm() * t.norm()).max(1e-300);
        if res.is_nan() || res >= MAX_RESIDUAL {
            return None;
        }
        let ti = t.clone().try_inverse()?;
        Some(ModalForm {
            blocks,
            b: &ti * &ss.b,
            c: &ss.c * &t,
            d: ss.d.clone(),
            t,
            cond,
        })
    }

    /// The block-diagonal Λ as a dense matrix.
    pub fn lambda(&self) -> DMatrix<f64> {
        let n = self.b.nrows();
        let mut l = DMatrix::zeros(n, n);
        for &(i, a, b) in &self.blocks {
            l[(i, i)] = a;
            if let Some(b) = b {
                l[(i, i + 1)] = b;
                l[(i + 1, i)] = -b;
                l[(i + 1, i + 1)] = a;
            }
        }
        l
    }
}

/// Stepping in modal form: ξ_{k+1} = Λ ξ_k + B̃ u_k (O(n) dynamics plus the dense input and output maps).
#[derive(Debug, Clone)]
pub struct ModalStepper {
    blocks: Vec<(usize, f64, f64, bool)>,
    m: usize,
    /// B̃ column-major (n × m), for the vectorised product.
    b: Vec<f64>,
    xi: Vec<f64>,
    next: Vec<f64>,
}

impl ModalStepper {
    pub fn new(f: &ModalForm) -> ModalStepper {
        let (n, m) = f.b.shape();
        let b = f.b.as_slice().to_vec();
        ModalStepper {
            blocks: f
                .blocks
                .iter()
                .map(|&(i, a, b)| (i, a, b.unwrap_or(0.0), b.is_some()))
                .collect(),
            m,
            b,
            xi: vec![0.0; n],
            next: vec![0.0; n],
        }
    }

    pub fn state(&self) -> &[f64] {
        &self.xi
    }

    pub fn set_state(&mut self, xi: &[f64]) {
        self.xi.copy_from_slice(xi);
    }

    /// ξ ← Λ ξ + B̃ u.
    #[inline]
    pub fn advance(&mut self, u: &[f64]) {
        debug_assert_eq!(u.len(), self.m);
        crate::rig::matvec::matvec(&mut self.next, &self.b, u);
        for &(i, a, b, pair) in &self.blocks {
            if pair {
                let (x0, x1) = (self.xi[i], self.xi[i + 1]);
                self.next[i] += a * x0 + b * x1;
                self.next[i + 1] += -b * x0 + a * x1;
            } else {
                self.next[i] += a * self.xi[i];
            }
        }
        std::mem::swap(&mut self.xi, &mut self.next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modal_form_has_the_same_transfer_function_and_steps_like_the_dense_one() {
        // two damped oscillators coupled, one real pole: 5 states, 2 inputs, 3 outputs
        let a = DMatrix::from_row_slice(
            5,
            5,
            &[
                0.0, 1.0, 0.0, 0.0, 0.0, -40.0, -0.4, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 2.0, 0.0, -900.0, -1.2,
                0.5, 0.0, 0.0, 0.0, 0.0, -7.0,
            ],
        );
        let b = DMatrix::from_fn(5, 2, |i, j| ((i + 2 * j) % 3) as f64 - 0.5);
        let c = DMatrix::from_fn(3, 5, |i, j| ((i * 5 + j) % 4) as f64 * 0.3 - 0.2);
        let d = DMatrix::from_fn(3, 2, |i, j| 0.1 * (i + j) as f64);
        let ss = StateSpace::new(a.clone(), b.clone(), c.clone(), d).unwrap();
        let f = ModalForm::new(&ss).unwrap();
        let back = StateSpace::new(f.lambda(), f.b.clone(), f.c.clone(), f.d.clone()).unwrap();
        for w in [0.0, 3.0, 30.0] {
            let s = Complex::new(0.1, w);
            let (h0, h1) = (ss.eval(s).unwrap(), back.eval(s).unwrap());
            assert!((h0 - &h1).norm() < 1e-10 * h1.norm().max(1.0), "ω = {w}");
        }
        // 100 steps of a discrete map A_d = I + 1e-3 A in both forms from the same state
        let ad = DMatrix::identity(5, 5) + &a * 1e-3;
        let bd = &b * 1e-3;
        let dss = StateSpace::new(ad.clone(), bd.clone(), c.clone(), DMatrix::zeros(3, 2)).unwrap();
        let df = ModalForm::new(&dss).unwrap();
        let mut st = ModalStepper::new(&df);
        let x0 = DVector::from_fn(5, |i, _| 0.2 * i as f64 - 0.3);
        let xi0 = df.t.clone().try_inverse().unwrap() * &x0;
        st.set_state(xi0.as_slice());
        let mut x = x0;
        for k in 0..100 {
            let u = [((k as f64) * 0.1).sin(), 1.0];
            x = &ad * &x + &bd * DVector::from_row_slice(&u);
            st.advance(&u);
        }
        let x_modal = &df.t * DVector::from_row_slice(st.state());
        let err = (x_modal - &x).norm() / x.norm();
        assert!(err < 1e-10, "{err:e} (cond T {:e})", df.cond);
    }
}
