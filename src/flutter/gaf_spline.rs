//! Q(ik) between the tabulated reduced frequencies: a natural cubic spline through every real and
//! imaginary element (the p-k and k methods need Q at the k each iteration lands on).
//!
//! Below the first tabulated k and above the last the spline is continued linearly and the point
//! is flagged, so a sweep can say "the k list does not bracket this k" instead of trusting an
//! extrapolation.

use super::error::{invalid, FlutterError};
use crate::aero::C64;
use nalgebra::DMatrix;

pub struct GafSpline {
    n: usize,
    k: Vec<f64>,
    /// Values and second derivatives at each knot, each n × n complex.
    y: Vec<DMatrix<C64>>,
    y2: Vec<DMatrix<C64>>,
    /// Value and slope at the first and the last knot, for the linear continuation.
    ends: [(DMatrix<C64>, DMatrix<C64>); 2],
}

impl GafSpline {
    /// From increasing reduced frequencies and Q at each (at least 2 points).
    pub fn new(k: &[f64], q: &[DMatrix<C64>]) -> Result<GafSpline, FlutterError> {
        if k.len() < 2 || k.len() != q.len() {
            return Err(invalid(
                "aero.reduced_frequencies",
                format!("{} values", k.len()),
                "the p-k and k methods need Q at 2 or more reduced frequencies",
            ));
        }
        if k.windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(invalid(
                "aero.reduced_frequencies",
                format!("{k:?}"),
                "must be strictly increasing",
            ));
        }
        let n = q[0].nrows();
        let m = k.len();
        // Tridiagonal system for the second derivatives, natural ends (y2 = 0), one right-hand
        // side per element, solved by the Thomas algorithm with the same factors for all.
        let mut y2 = vec![DMatrix::<C64>::zeros(n, n); m];
        if m > 2 {
            let mut diag = vec![0.0; m];
            let mut rhs: Vec<DMatrix<C64>> = vec![DMatrix::zeros(n, n); m];
            for i in 1..m - 1 {
                let (h0, h1) = (k[i] - k[i - 1], k[i + 1] - k[i]);
                diag[i] = 2.0 * (h0 + h1);
                rhs[i] = ((&q[i + 1] - &q[i]) / C64::from(h1) - (&q[i] - &q[i - 1]) / C64::from(h0)) * C64::from(6.0);
            }
            // forward elimination over i = 1..m-2 (sub/super diagonal h_i)
            for i in 2..m - 1 {
                let h = k[i] - k[i - 1];
                let w = h / diag[i - 1];
                diag[i] -= w * h;
                let prev = rhs[i - 1].clone();
                rhs[i] -= prev * C64::from(w);
            }
            for i in (1..m - 1).rev() {
                let mut r = rhs[i].clone();
                if i + 1 < m - 1 {
                    let h = k[i + 1] - k[i];
                    r -= &y2[i + 1] * C64::from(h);
                }
                y2[i] = r / C64::from(diag[i]);
            }
        }
        let mut s = GafSpline {
            n,
            k: k.to_vec(),
            y: q.to_vec(),
            y2,
            ends: [
                (DMatrix::zeros(n, n), DMatrix::zeros(n, n)),
                (DMatrix::zeros(n, n), DMatrix::zeros(n, n)),
            ],
        };
        s.ends = [s.interval(0, k[0]), s.interval(m - 2, k[m - 1])];
        Ok(s)
    }

    pub fn n_modes(&self) -> usize {
        self.n
    }

    pub fn k_range(&self) -> (f64, f64) {
        (self.k[0], *self.k.last().unwrap())
    }

    /// Is k inside the tabulated range (with a 1e-9 relative margin)?
    pub fn in_range(&self, k: f64) -> bool {
        let (a, b) = self.k_range();
        let tol = 1e-9 * b.abs().max(1.0);
        k >= a - tol && k <= b + tol
    }

    /// Q(ik) alone (what every p-k and k-method iteration needs).
    pub fn value(&self, k: f64) -> DMatrix<C64> {
        let last = self.k.len() - 1;
        if k <= self.k[0] || k >= self.k[last] {
            let (e, at) = if k <= self.k[0] {
                (&self.ends[0], self.k[0])
            } else {
                (&self.ends[1], self.k[last])
            };
            return &e.0 + &e.1 * C64::from(k - at);
        }
        let i = self.k.partition_point(|v| *v <= k).clamp(1, last) - 1;
        let (k0, k1) = (self.k[i], self.k[i + 1]);
        let h = k1 - k0;
        let a = (k1 - k) / h;
        let b = (k - k0) / h;
        let c = (a * a * a - a) * h * h / 6.0;
        let d = (b * b * b - b) * h * h / 6.0;
        let (y0, y1, s0, s1) = (&self.y[i], &self.y[i + 1], &self.y2[i], &self.y2[i + 1]);
        // one pass over the four column-major slices (the p-k sweeps call this for every root and step,
        // and the indexed from_fn closure was a sixth of `study table2`'s time)
        let mut out = DMatrix::zeros(self.n, self.n);
        for ((((o, &p0), &p1), &q0), &q1) in out
            .as_mut_slice()
            .iter_mut()
            .zip(y0.as_slice())
            .zip(y1.as_slice())
            .zip(s0.as_slice())
            .zip(s1.as_slice())
        {
            *o = p0 * a + p1 * b + q0 * c + q1 * d;
        }
        out
    }

    /// Q(ik) and dQ/dk.
    pub fn eval(&self, k: f64) -> (DMatrix<C64>, DMatrix<C64>) {
        let m = self.k.len();
        let last = m - 1;
        if k <= self.k[0] || k >= self.k[last] {
            // linear continuation with the end slope
            let (e, at) = if k <= self.k[0] {
                (&self.ends[0], self.k[0])
            } else {
                (&self.ends[1], self.k[last])
            };
            return (&e.0 + &e.1 * C64::from(k - at), e.1.clone());
        }
        let i = match self.k.binary_search_by(|v| v.partial_cmp(&k).unwrap()) {
            Ok(i) => i.min(last - 1),
            Err(i) => i - 1,
        };
        self.interval(i, k)
    }

    /// Value and slope of the cubic on [k_i, k_{i+1}] at x.
    fn interval(&self, i: usize, x: f64) -> (DMatrix<C64>, DMatrix<C64>) {
        let (k0, k1) = (self.k[i], self.k[i + 1]);
        let h = k1 - k0;
        let a = (k1 - x) / h;
        let b = (x - k0) / h;
        let c = (a * a * a - a) * h * h / 6.0;
        let d = (b * b * b - b) * h * h / 6.0;
        let da = -1.0 / h;
        let db = 1.0 / h;
        let dc = -(3.0 * a * a - 1.0) * h / 6.0;
        let dd = (3.0 * b * b - 1.0) * h / 6.0;
        let (y0, y1, s0, s1) = (&self.y[i], &self.y[i + 1], &self.y2[i], &self.y2[i + 1]);
        let mut v = DMatrix::zeros(self.n, self.n);
        let mut dv = DMatrix::zeros(self.n, self.n);
        for j in 0..self.n * self.n {
            v[j] = y0[j] * a + y1[j] * b + s0[j] * c + s1[j] * d;
            dv[j] = y0[j] * da + y1[j] * db + s0[j] * dc + s1[j] * dd;
        }
        (v, dv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic spline reproduces a smooth function to O(h⁴) inside and its knots exactly.
    #[test]
    fn spline_interpolates_smooth_data() {
        let f = |k: f64| C64::new((2.0 * k).sin(), k * k * (1.0 + k).ln());
        let ks: Vec<f64> = (0..=20).map(|i| 0.05 * i as f64).collect();
        let q: Vec<DMatrix<C64>> = ks.iter().map(|&k| DMatrix::from_element(2, 2, f(k))).collect();
        let s = GafSpline::new(&ks, &q).unwrap();
        for &k in &ks {
            assert!((s.eval(k).0[(0, 0)] - f(k)).norm() < 1e-14);
            assert!((s.value(k)[(1, 1)] - f(k)).norm() < 1e-14);
        }
        let mut worst: f64 = 0.0;
        for i in 0..200 {
            let k = 0.1 + 0.8 * i as f64 / 199.0; // natural ends: O(h²) near the ends, O(h⁴) inside
            worst = worst.max((s.eval(k).0[(1, 0)] - f(k)).norm());
            assert!((s.value(k) - s.eval(k).0).norm() < 1e-15);
        }
        assert!(worst < 1e-4, "interior error {worst}");
        // the slope by central difference
        let (k, h) = (0.437, 1e-6);
        let fd = (s.eval(k + h).0[(0, 1)] - s.eval(k - h).0[(0, 1)]) / C64::from(2.0 * h);
        assert!((fd - s.eval(k).1[(0, 1)]).norm() < 1e-6);
        assert!(!s.in_range(1.2) && s.in_range(1.0) && s.in_range(0.0));
    }
}
