//! Small dense eigen tools shared by the sweeps: the roots of M s² + C s + K, the null vector of
//! a nearly singular T(s), Newton refinement of one root of a nonlinear eigenproblem T(s) x = 0,
//! and the modal assurance criterion used to track branches.

use crate::aero::C64;
use crate::linalg::{eigenvalues, EigenError};
use nalgebra::{DMatrix, DVector};

/// Eigenvalues of the companion form [[0, I], [−M⁻¹K, −M⁻¹C]] with Im ≥ 0 (one of each pair).
pub fn quadratic_roots(minv: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>) -> Result<Vec<C64>, EigenError> {
    let n = minv.nrows();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-(minv * k)));
    a.view_mut((n, n), (n, n)).copy_from(&(-(minv * c)));
    Ok(upper_half(eigenvalues(&a, "p-k companion matrix")?.into_iter()))
}

/// The roots of a real matrix with Im ≥ 0 (one of each conjugate pair; real roots kept).
pub fn upper_half(all: impl Iterator<Item = C64>) -> Vec<C64> {
    let v: Vec<C64> = all.collect();
    let scale = v.iter().map(|s| s.norm()).fold(1e-300, f64::max);
    v.into_iter().filter(|s| s.im >= -1e-12 * scale).collect()
}

/// The null vector of T (nearly singular at an eigenvalue): two steps of inverse iteration,
/// normalised to unit length. None when T's LU breaks down completely.
pub fn null_vector(t: &DMatrix<C64>) -> Option<DVector<C64>> {
    let n = t.nrows();
    let scale = t.iter().map(|v| v.norm()).fold(1e-300, f64::max);
    let lu = t.clone().lu();
    let mut x = DVector::from_fn(n, |i, _| C64::new(1.0 + 0.1 * i as f64, 0.05 * i as f64));
    for _ in 0..2 {
        let y = match lu.solve(&x) {
            Some(y) if y.iter().all(|v| v.re.is_finite() && v.im.is_finite()) => y,
            _ => {
                // exactly singular: nudge the diagonal by a rounding-level shift
                let mut tt = t.clone();
                for i in 0..n {
                    tt[(i, i)] += C64::new(1e-13 * scale, 0.0);
                }
                tt.lu().solve(&x)?
            }
        };
        let nrm = y.norm();
        if !(nrm.is_finite() && nrm > 0.0) {
            return None;
        }
        x = y / C64::from(nrm);
    }
    Some(x)
}

/// |aᴴ b|² / (|a|² |b|²).
pub fn mac(a: &DVector<C64>, b: &DVector<C64>) -> f64 {
    let d = a.dotc(b).norm_sqr();
    let n = a.norm_squared() * b.norm_squared();
    if n > 0.0 {
        d / n
    } else {
        0.0
    }
}

/// Newton's method for one eigenpair of T(s) x = 0 (nonlinear inverse iteration, Ruhe 1973):
/// solve T(s) u = T'(s) x, then s ← s − (wᴴx)/(wᴴu), x ← u/(wᴴu), with w fixed (the previous
/// eigenvector). `t` returns (T(s), T'(s)). Converges quadratically to a simple eigenvalue near s.
pub struct Refined {
    pub s: C64,
    pub x: DVector<C64>,
    pub iterations: usize,
}

pub fn refine(
    t: &dyn Fn(C64) -> (DMatrix<C64>, DMatrix<C64>),
    s0: C64,
    x0: &DVector<C64>,
    tol: f64,
    max_iterations: usize,
) -> Option<Refined> {
    let w = x0.clone() / C64::from(x0.norm().max(1e-300));
    let mut s = s0;
    let mut x = w.clone();
    for it in 1..=max_iterations {
        let (tm, dt) = t(s);
        let rhs = &dt * &x;
        let u = tm.lu().solve(&rhs)?;
        let wu = w.dotc(&u);
        if !(wu.norm() > 0.0 && wu.re.is_finite() && wu.im.is_finite()) {
            return None;
        }
        let wx = w.dotc(&x);
        let ds = wx / wu;
        s -= ds;
        x = u / wu;
        if !(s.re.is_finite() && s.im.is_finite()) {
            return None;
        }
        if ds.norm() <= tol * s.norm().max(1e-8) {
            let nx = x.norm();
            return Some(Refined {
                s,
                x: x / C64::from(nx),
                iterations: it,
            });
        }
    }
    None
}

/// One end of a bracket: abscissa, function value, and whatever the caller continues from.
pub struct BracketEnd<S> {
    pub x: f64,
    pub f: f64,
    pub state: S,
}

/// Illinois regula falsi on a sign change of f between `a` and `b` (either order). `eval(x, lo,
/// hi)` solves at x continuing from the bracket's ends and returns (f(x), its state, whether f is
/// zero to the solver's precision); None aborts. Stops at 1e-12 relative bracket width.
pub fn illinois<S: Clone>(
    a: BracketEnd<S>,
    b: BracketEnd<S>,
    mut eval: impl FnMut(f64, &BracketEnd<S>, &BracketEnd<S>) -> Option<(f64, S, bool)>,
) -> Option<(f64, S)> {
    let (mut lo, mut hi) = (a, b);
    let mut side = 0i32;
    let mut best = None;
    for _ in 0..100 {
        let x = (lo.x * hi.f - hi.x * lo.f) / (hi.f - lo.f);
        let inside = x.is_finite() && x > lo.x.min(hi.x) && x < lo.x.max(hi.x);
        let x = if inside { x } else { 0.5 * (lo.x + hi.x) };
        let (f, state, at_zero) = eval(x, &lo, &hi)?;
        best = Some((x, state.clone()));
        if at_zero || (hi.x - lo.x).abs() <= 1e-12 * hi.x.abs().max(lo.x.abs()) {
            break;
        }
        // the end that keeps its sign is halved when the same end moves twice (Illinois)
        if (f < 0.0) == (lo.f < 0.0) {
            lo = BracketEnd { x, f, state };
            if side == -1 {
                hi.f *= 0.5;
            }
            side = -1;
        } else {
            hi = BracketEnd { x, f, state };
            if side == 1 {
                lo.f *= 0.5;
            }
            side = 1;
        }
    }
    best
}
