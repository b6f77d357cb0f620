//! A plain continuous (or discrete) state space (A, B, C, D) and the interconnections the
//! mixed-sensitivity problem needs: block-diagonal append, series, linear fractional closure,
//! and evaluation at a complex frequency.

use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateSpace {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

impl StateSpace {
    /// Checks that the four blocks agree in size.
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: DMatrix<f64>) -> Result<Self, String> {
        let n = a.nrows();
        if a.ncols() != n || b.nrows() != n || c.ncols() != n || d.nrows() != c.nrows() || d.ncols() != b.ncols() {
            return Err(format!(
                "inconsistent state-space sizes: A {}x{}, B {}x{}, C {}x{}, D {}x{}",
                a.nrows(),
                a.ncols(),
                b.nrows(),
                b.ncols(),
                c.nrows(),
                c.ncols(),
                d.nrows(),
                d.ncols()
            ));
        }
        Ok(StateSpace { a, b, c, d })
    }

    /// A static gain (no states).
    pub fn gain(d: DMatrix<f64>) -> Self {
        let (p, m) = d.shape();
        StateSpace {
            a: DMatrix::zeros(0, 0),
            b: DMatrix::zeros(0, m),
            c: DMatrix::zeros(p, 0),
            d,
        }
    }

    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }

    /// Block-diagonal stacking: inputs and outputs of `self` first.
    pub fn append(&self, o: &StateSpace) -> StateSpace {
        let (n1, n2) = (self.n_states(), o.n_states());
        let (m1, m2) = (self.n_inputs(), o.n_inputs());
        let (p1, p2) = (self.n_outputs(), o.n_outputs());
        let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
        a.view_mut((0, 0), (n1, n1)).copy_from(&self.a);
        a.view_mut((n1, n1), (n2, n2)).copy_from(&o.a);
        let mut b = DMatrix::zeros(n1 + n2, m1 + m2);
        b.view_mut((0, 0), (n1, m1)).copy_from(&self.b);
        b.view_mut((n1, m1), (n2, m2)).copy_from(&o.b);
        let mut c = DMatrix::zeros(p1 + p2, n1 + n2);
        c.view_mut((0, 0), (p1, n1)).copy_from(&self.c);
        c.view_mut((p1, n1), (p2, n2)).copy_from(&o.c);
        let mut d = DMatrix::zeros(p1 + p2, m1 + m2);
        d.view_mut((0, 0), (p1, m1)).copy_from(&self.d);
        d.view_mut((p1, m1), (p2, m2)).copy_from(&o.d);
        StateSpace { a, b, c, d }
    }

    /// `next ∘ self`: the output of `self` drives `next`. States [x_self; x_next].
    pub fn then(&self, next: &StateSpace) -> StateSpace {
        let (n1, n2) = (self.n_states(), next.n_states());
        let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
        a.view_mut((0, 0), (n1, n1)).copy_from(&self.a);
        a.view_mut((n1, 0), (n2, n1)).copy_from(&(&next.b * &self.c));
        a.view_mut((n1, n1), (n2, n2)).copy_from(&next.a);
        let mut b = DMatrix::zeros(n1 + n2, self.n_inputs());
        b.view_mut((0, 0), (n1, self.n_inputs())).copy_from(&self.b);
        b.view_mut((n1, 0), (n2, self.n_inputs()))
            .copy_from(&(&next.b * &self.d));
        let mut c = DMatrix::zeros(next.n_outputs(), n1 + n2);
        c.view_mut((0, 0), (next.n_outputs(), n1))
            .copy_from(&(&next.d * &self.c));
        c.view_mut((0, n1), (next.n_outputs(), n2)).copy_from(&next.c);
        StateSpace {
            a,
            b,
            c,
            d: &next.d * &self.d,
        }
    }

    /// Lower linear fractional transformation F_l(P, K) with P partitioned by `n_w` disturbance
    /// inputs and `n_z` performance outputs (the rest are u and y) and u = K y. Needs I − D22 D_K
    /// invertible. States [x_P; x_K].
    pub fn lft(&self, k: &StateSpace, n_w: usize, n_z: usize) -> Result<StateSpace, String> {
        let n = self.n_states();
        let nk = k.n_states();
        let n_u = self.n_inputs() - n_w;
        let n_y = self.n_outputs() - n_z;
        if k.n_inputs() != n_y || k.n_outputs() != n_u {
            return Err(format!(
                "controller is {}x{} but the plant has {} measurements and {} controls",
                k.n_outputs(),
                k.n_inputs(),
                n_y,
                n_u
            ));
        }
        let b1 = self.b.columns(0, n_w);
        let b2 = self.b.columns(n_w, n_u);
        let c1 = self.c.rows(0, n_z);
        let c2 = self.c.rows(n_z, n_y);
        let d11 = self.d.view((0, 0), (n_z, n_w));
        let d12 = self.d.view((0, n_w), (n_z, n_u));
        let d21 = self.d.view((n_z, 0), (n_y, n_w));
        let d22 = self.d.view((n_z, n_w), (n_y, n_u));
        // u = D_K y + C_K x_K, y = C2 x + D21 w + D22 u → (I − D22 D_K) y = C2 x + D21 w + D22 C_K x_K.
        let m = DMatrix::identity(n_y, n_y) - d22 * &k.d;
        let mi = m
            .try_inverse()
            .ok_or_else(|| "I − D22 D_K is singular: the loop is not well posed".to_string())?;
        // y = Y_x x + Y_k x_K + Y_w w
        let y_x = &mi * c2;
        let y_k = &mi * d22 * &k.c;
        let y_w = &mi * d21;
        // u = D_K y + C_K x_K
        let u_x = &k.d * &y_x;
        let u_k = &k.d * &y_k + &k.c;
        let u_w = &k.d * &y_w;
        let mut a = DMatrix::zeros(n + nk, n + nk);
        a.view_mut((0, 0), (n, n)).copy_from(&(&self.a + b2 * &u_x));
        a.view_mut((0, n), (n, nk)).copy_from(&(b2 * &u_k));
        a.view_mut((n, 0), (nk, n)).copy_from(&(&k.b * &y_x));
        a.view_mut((n, n), (nk, nk)).copy_from(&(&k.a + &k.b * &y_k));
        let mut b = DMatrix::zeros(n + nk, n_w);
        b.view_mut((0, 0), (n, n_w)).copy_from(&(b1 + b2 * &u_w));
        b.view_mut((n, 0), (nk, n_w)).copy_from(&(&k.b * &y_w));
        let mut c = DMatrix::zeros(n_z, n + nk);
        c.view_mut((0, 0), (n_z, n)).copy_from(&(c1 + d12 * &u_x));
        c.view_mut((0, n), (n_z, nk)).copy_from(&(d12 * &u_k));
        let d = d11 + d12 * &u_w;
        Ok(StateSpace { a, b, c, d })
    }

    /// H(s) = C (sI − A)⁻¹ B + D; None where sI − A is singular.
    pub fn eval(&self, s: Complex<f64>) -> Option<DMatrix<Complex<f64>>> {
        let n = self.n_states();
        let cx = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
        if n == 0 {
            return Some(cx(&self.d));
        }
        let mut m = -cx(&self.a);
        for i in 0..n {
            m[(i, i)] += s;
        }
        let x = m.lu().solve(&cx(&self.b))?;
        Some(cx(&self.c) * x + cx(&self.d))
    }

    /// Largest real part of the eigenvalues of A (−∞ for a static gain); bounded, so a NaN in A
    /// is an error rather than a hang.
    pub fn spectral_abscissa(&self) -> Result<f64, crate::linalg::EigenError> {
        Ok(self
            .poles("state matrix A")?
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::test_systems::first_order;

    #[test]
    fn series_multiplies_transfer_functions() {
        let g1 = first_order(2.0, 3.0);
        let g2 = first_order(5.0, 7.0);
        let s = Complex::new(0.3, 1.7);
        let h = g1.then(&g2).eval(s).unwrap()[(0, 0)];
        let want = Complex::new(3.0, 0.0) / (s + 2.0) * Complex::new(7.0, 0.0) / (s + 5.0);
        assert!((h - want).norm() < 1e-12);
    }

    #[test]
    fn lft_of_unity_feedback_is_the_sensitivity() {
        // P = [w - G u ; w - G u] (z = e, y = e), K static k: S = 1 / (1 + k G).
        let g = first_order(1.0, 2.0);
        let a = g.a.clone();
        let b = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
        let c = DMatrix::from_row_slice(2, 1, &[-2.0, -2.0]);
        let d = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, 0.0]);
        let p = StateSpace::new(a, b, c, d).unwrap();
        let k = StateSpace::gain(DMatrix::from_element(1, 1, 3.0));
        let cl = p.lft(&k, 1, 1).unwrap();
        let s = Complex::new(0.0, 2.0);
        let gs = Complex::new(2.0, 0.0) / (s + 1.0);
        let want = Complex::new(1.0, 0.0) / (Complex::new(1.0, 0.0) + gs * 3.0);
        assert!((cl.eval(s).unwrap()[(0, 0)] - want).norm() < 1e-12);
    }
}
