//! Test-only reference exponential in double-double arithmetic (about 32 significant digits):
//! Taylor series of A/2ˢ (‖A/2ˢ‖₁ ≤ 1/2, 40 terms) squared s times. Slow and simple, so it
//! shares nothing with nalgebra's Padé approximant or with the balancing under test.

use nalgebra::DMatrix;

/// hi + lo with |lo| ≤ ulp(hi)/2.
#[derive(Clone, Copy, Debug)]
struct Dd(f64, f64);

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd(s, (a - (s - bb)) + (b - bb))
}

fn quick(s: f64, e: f64) -> Dd {
    let h = s + e;
    Dd(h, e - (h - s))
}

impl std::ops::Add for Dd {
    type Output = Dd;
    fn add(self, o: Dd) -> Dd {
        let s = two_sum(self.0, o.0);
        let t = two_sum(self.1, o.1);
        let s = quick(s.0, s.1 + t.0);
        quick(s.0, s.1 + t.1)
    }
}

impl std::ops::Mul for Dd {
    type Output = Dd;
    fn mul(self, o: Dd) -> Dd {
        let p = self.0 * o.0;
        let e = self.0.mul_add(o.0, -p);
        quick(p, e + (self.0 * o.1 + self.1 * o.0))
    }
}

const ZERO: Dd = Dd(0.0, 0.0);

struct Mat {
    n: usize,
    v: Vec<Dd>,
}

impl Mat {
    fn mul(&self, o: &Mat) -> Mat {
        let n = self.n;
        let mut v = vec![ZERO; n * n];
        for i in 0..n {
            for k in 0..n {
                let a = self.v[i * n + k];
                if a.0 == 0.0 {
                    continue;
                }
                for j in 0..n {
                    v[i * n + j] = v[i * n + j] + a * o.v[k * n + j];
                }
            }
        }
        Mat { n, v }
    }
}

/// exp(A) to about 1e-25 relative of its norm, rounded to f64.
pub fn exp_double_double(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let norm1 = (0..n).map(|j| a.column(j).lp_norm(1)).fold(0.0, f64::max);
    let s = if norm1 > 0.5 {
        (norm1 / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let scale = 2f64.powi(-s); // exact
    let x = Mat {
        n,
        v: (0..n * n).map(|k| Dd(a[(k / n, k % n)] * scale, 0.0)).collect(),
    };
    // Σ X^k / k!, term by term
    let mut sum = Mat {
        n,
        v: (0..n * n)
            .map(|k| if k / n == k % n { Dd(1.0, 0.0) } else { ZERO })
            .collect(),
    };
    let mut term = Mat { n, v: sum.v.clone() };
    for k in 1..=40 {
        term = term.mul(&x);
        let inv_k = Dd(1.0 / k as f64, 0.0);
        // 1/k in double-double: one Newton step on k·y = 1
        let r = Dd(1.0, 0.0) + Dd(-(k as f64), 0.0) * inv_k;
        let inv_k = inv_k + r * inv_k;
        for t in term.v.iter_mut() {
            *t = *t * inv_k;
        }
        for (su, t) in sum.v.iter_mut().zip(&term.v) {
            *su = *su + *t;
        }
    }
    for _ in 0..s {
        sum = sum.mul(&sum);
    }
    DMatrix::from_fn(n, n, |i, j| {
        let d = sum.v[i * n + j];
        d.0 + d.1
    })
}

#[test]
fn reference_exponential_of_a_rotation_generator() {
    // exp([[0, θ], [−θ, 0]]) = [[cos θ, sin θ], [−sin θ, cos θ]], θ large enough to need squarings
    let t = 37.25;
    let e = exp_double_double(&DMatrix::from_row_slice(2, 2, &[0.0, t, -t, 0.0]));
    assert!((e[(0, 0)] - t.cos()).abs() < 1e-15 && (e[(0, 1)] - t.sin()).abs() < 1e-15);
    assert!((e[(1, 0)] + t.sin()).abs() < 1e-15 && (e[(1, 1)] - t.cos()).abs() < 1e-15);
}
