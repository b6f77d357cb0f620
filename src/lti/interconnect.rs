//! Closing a block-diagonal system on itself through a static wiring matrix, and picking channels: with
//! `append` and `then` this is all an interconnection of blocks (rig, controller, aero, delay) needs, in the
//! spirit of MATLAB's `connect`: stack the blocks, say which output drives which input, close.

use super::StateSpace;
use nalgebra::DMatrix;

impl StateSpace {
    /// Inputs u = H y + w (H: inputs × outputs), so the result maps the external w (one per input of `self`)
    /// to the outputs y. Needs I − D H invertible (no algebraic loop without a unique solution):
    ///   y = (I − D H)⁻¹ (C x + D w),  ẋ = A x + B H y + B w.
    pub fn close(&self, h: &DMatrix<f64>) -> Result<StateSpace, String> {
        let (p, m) = (self.n_outputs(), self.n_inputs());
        if h.shape() != (m, p) {
            return Err(format!(
                "wiring matrix is {}x{}, the system has {m} inputs and {p} outputs",
                h.nrows(),
                h.ncols()
            ));
        }
        let lhs = DMatrix::identity(p, p) - &self.d * h;
        let mi = lhs.try_inverse().ok_or_else(|| {
            "I − D H is singular: the interconnection has an algebraic loop with no unique solution".to_string()
        })?;
        if mi.iter().any(|v| !v.is_finite()) {
            return Err("I − D H is not invertible to working precision".into());
        }
        let c = &mi * &self.c;
        let d = &mi * &self.d;
        let bh = &self.b * h;
        let a = &self.a + &bh * &c;
        let b = &self.b + &bh * &d;
        Ok(StateSpace { a, b, c, d })
    }

    /// The outputs with the given indices, in that order.
    pub fn outputs(&self, rows: &[usize]) -> StateSpace {
        StateSpace {
            a: self.a.clone(),
            b: self.b.clone(),
            c: self.c.select_rows(rows),
            d: self.d.select_rows(rows),
        }
    }

    /// The inputs with the given indices, in that order.
    pub fn inputs(&self, cols: &[usize]) -> StateSpace {
        StateSpace {
            a: self.a.clone(),
            b: self.b.select_columns(cols),
            c: self.c.clone(),
            d: self.d.select_columns(cols),
        }
    }

    /// Eigenvalues of A (bounded: an error, not a hang, on NaN or a stalled QR iteration).
    pub fn poles(&self, what: &str) -> Result<Vec<nalgebra::Complex<f64>>, crate::linalg::EigenError> {
        if self.n_states() == 0 {
            return Ok(vec![]);
        }
        crate::linalg::eigenvalues(&self.a, what)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::test_systems::first_order;
    use nalgebra::Complex;

    #[test]
    fn closing_negative_unity_feedback_gives_g_over_one_plus_g() {
        // G = 2/(s+1) with u = −y + w: y/w = G / (1 + G) = 2 / (s + 3)
        let g = first_order(1.0, 2.0);
        let cl = g.close(&DMatrix::from_element(1, 1, -1.0)).unwrap();
        let s = Complex::new(0.2, 1.3);
        let want = Complex::new(2.0, 0.0) / (s + 3.0);
        assert!((cl.eval(s).unwrap()[(0, 0)] - want).norm() < 1e-12);
        assert!((cl.poles("test").unwrap()[0].re + 3.0).abs() < 1e-12);
    }

    #[test]
    fn an_algebraic_loop_through_feedthrough_is_solved() {
        // y = 0.5 u (static), u = y + w → y = 0.5 (y + w) → y = w
        let g = StateSpace::gain(DMatrix::from_element(1, 1, 0.5));
        let cl = g.close(&DMatrix::from_element(1, 1, 1.0)).unwrap();
        assert!((cl.d[(0, 0)] - 1.0).abs() < 1e-15);
        // gain 1 with unit positive feedback has no solution
        let g = StateSpace::gain(DMatrix::from_element(1, 1, 1.0));
        assert!(g.close(&DMatrix::from_element(1, 1, 1.0)).is_err());
    }

    #[test]
    fn two_blocks_in_a_loop_equal_the_series_formula() {
        // G1 then G2 with the output of G2 fed back negatively into G1: y2/w = G1 G2 / (1 + G1 G2)
        let (g1, g2) = (first_order(2.0, 3.0), first_order(5.0, 7.0));
        let sys = g1.append(&g2); // u = [u1, u2], y = [y1, y2]
        let h = DMatrix::from_row_slice(2, 2, &[0.0, -1.0, 1.0, 0.0]); // u1 = −y2 + w1, u2 = y1
        let cl = sys.close(&h).unwrap().inputs(&[0]).outputs(&[1]);
        let s = Complex::new(0.0, 2.5);
        let l = Complex::new(3.0, 0.0) / (s + 2.0) * Complex::new(7.0, 0.0) / (s + 5.0);
        let want = l / (Complex::new(1.0, 0.0) + l);
        assert!((cl.eval(s).unwrap()[(0, 0)] - want).norm() < 1e-12);
    }
}
