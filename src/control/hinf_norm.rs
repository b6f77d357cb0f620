//! ‖T‖∞ of a stable continuous system by a frequency sweep: σ̄(C(jωI − A)⁻¹B + D) on a log grid
//! that also holds every pole's natural and damped frequency (where lightly damped peaks sit), then a
//! golden-section refinement around each of the largest grid maxima. A is reduced once to upper
//! Hessenberg form, A = Q H Qᵀ, so each frequency costs one O(n²) Hessenberg solve.

use super::ss::StateSpace;
use nalgebra::{Complex, DMatrix};

type C64 = Complex<f64>;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormOptions {
    /// Log-spaced points per decade.
    pub points_per_decade: usize,
    /// How many grid maxima are refined.
    pub refine_peaks: usize,
    /// Golden-section steps per refined peak.
    pub refine_iterations: usize,
}

impl Default for NormOptions {
    fn default() -> Self {
        NormOptions {
            points_per_decade: 30,
            refine_peaks: 6,
            refine_iterations: 30,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormResult {
    pub norm: f64,
    /// Where the peak is (rad/s; +∞ if at infinite frequency).
    pub omega_rad_s: f64,
}

/// A system prepared for fast evaluation along the imaginary axis.
pub struct FrequencyEvaluator {
    h: DMatrix<f64>,
    qb: DMatrix<f64>,
    cq: DMatrix<f64>,
    d: DMatrix<f64>,
    /// Scratch: column-major n × (n + m) complex.
    work: Vec<C64>,
}

impl FrequencyEvaluator {
    pub fn new(sys: &StateSpace) -> Self {
        let n = sys.n_states();
        let (q, h) = if n > 0 {
            sys.a.clone().hessenberg().unpack()
        } else {
            (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0))
        };
        let qb = q.transpose() * &sys.b;
        let cq = &sys.c * &q;
        let m = sys.n_inputs();
        FrequencyEvaluator {
            h,
            qb,
            cq,
            d: sys.d.clone(),
            work: vec![C64::new(0.0, 0.0); n * (n + m)],
        }
    }

    /// H(s) at s (usually jω): None if sI − A is numerically singular.
    pub fn eval(&mut self, s: C64) -> Option<DMatrix<C64>> {
        let n = self.h.nrows();
        let m = self.qb.ncols();
        let p = self.cq.nrows();
        let mut out = self.d.map(|v| C64::new(v, 0.0));
        if n == 0 {
            return Some(out);
        }
        let ld = n;
        let w = &mut self.work;
        // W = [sI − H | Qᵀ B], column-major.
        for j in 0..n {
            for i in 0..n {
                w[j * ld + i] = if i <= j + 1 {
                    C64::new(-self.h[(i, j)], 0.0)
                } else {
                    C64::new(0.0, 0.0)
                };
            }
            w[j * ld + j] += s;
        }
        for j in 0..m {
            for i in 0..n {
                w[(n + j) * ld + i] = C64::new(self.qb[(i, j)], 0.0);
            }
        }
        // Gaussian elimination on the Hessenberg matrix: only row k+1 has a subdiagonal entry.
        let cols = n + m;
        for k in 0..n {
            if k + 1 < n && w[k * ld + k + 1].norm_sqr() > w[k * ld + k].norm_sqr() {
                for j in k..cols {
                    w.swap(j * ld + k, j * ld + k + 1);
                }
            }
            let piv = w[k * ld + k];
            if piv.norm_sqr() == 0.0 || !piv.re.is_finite() {
                return None;
            }
            if k + 1 < n {
                let l = w[k * ld + k + 1] / piv;
                if l.norm_sqr() != 0.0 {
                    for j in k..cols {
                        let t = w[j * ld + k];
                        w[j * ld + k + 1] -= l * t;
                    }
                }
            }
        }
        // Back substitution for the m right-hand sides.
        for r in 0..m {
            let col = (n + r) * ld;
            for i in (0..n).rev() {
                let mut acc = w[col + i];
                for j in i + 1..n {
                    acc -= w[j * ld + i] * w[col + j];
                }
                w[col + i] = acc / w[i * ld + i];
            }
        }
        for i in 0..p {
            for r in 0..m {
                let col = (n + r) * ld;
                let mut acc = C64::new(0.0, 0.0);
                for j in 0..n {
                    acc += w[col + j] * self.cq[(i, j)];
                }
                out[(i, r)] += acc;
            }
        }
        Some(out)
    }

    /// σ̄(H(jω)); +∞ where singular.
    pub fn sigma_max(&mut self, omega: f64) -> f64 {
        match self.eval(C64::new(0.0, omega)) {
            Some(h) => max_singular_value(&h),
            None => f64::INFINITY,
        }
    }
}

pub fn max_singular_value(h: &DMatrix<C64>) -> f64 {
    if h.is_empty() {
        return 0.0;
    }
    // σ̄² = λmax of the smaller Gram matrix (Hermitian).
    let g = if h.nrows() >= h.ncols() {
        h.adjoint() * h
    } else {
        h * h.adjoint()
    };
    // Bounded: a non-finite response gives NaN (callers reject it) instead of a hang.
    super::bounded::hermitian_max_eigenvalue(&g, "Gram matrix of a frequency response")
        .map(|v| v.max(0.0).sqrt())
        .unwrap_or(f64::NAN)
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NormError {
    #[error("the system is not stable (spectral abscissa {0:e}): its H∞ norm is infinite")]
    Unstable(f64),
    #[error("H∞ norm: {0}")]
    Eigen(#[from] crate::linalg::EigenError),
    #[error("H∞ norm: the frequency response is not finite (at {0:e} rad/s)")]
    NotFinite(f64),
}

/// The frequency grid for a sweep: log-spaced over the poles' range plus the poles' frequencies.
pub fn grid(sys: &StateSpace, opts: &NormOptions) -> Result<Vec<f64>, NormError> {
    let ev = crate::linalg::eigenvalues(&sys.a, "closed-loop A")?;
    let mags: Vec<f64> = ev.iter().map(|z| z.norm()).filter(|v| *v > 0.0).collect();
    let lo = mags.iter().cloned().fold(1.0, f64::min) * 1e-2;
    let hi = mags.iter().cloned().fold(1.0, f64::max) * 1e2;
    let decades = (hi / lo).log10();
    let npts = ((decades * opts.points_per_decade as f64).ceil() as usize).max(2);
    let mut w: Vec<f64> = (0..=npts)
        .map(|k| lo * 10f64.powf(decades * k as f64 / npts as f64))
        .collect();
    for z in &ev {
        if z.im > 0.0 {
            w.push(z.im);
            w.push(z.norm());
        }
    }
    w.sort_by(|a, b| a.total_cmp(b));
    w.dedup();
    Ok(w)
}

/// ‖sys‖∞ of a stable system.
pub fn hinf_norm(sys: &StateSpace, opts: &NormOptions) -> Result<NormResult, NormError> {
    let abscissa = sys.spectral_abscissa()?;
    if abscissa.is_nan() || abscissa >= 0.0 {
        return Err(NormError::Unstable(abscissa));
    }
    let mut ev = FrequencyEvaluator::new(sys);
    let w = grid(sys, opts)?;
    let vals: Vec<f64> = w.iter().map(|&om| ev.sigma_max(om)).collect();
    if let Some(i) = vals.iter().position(|v| v.is_nan()) {
        return Err(NormError::NotFinite(w[i]));
    }
    let mut best = NormResult {
        norm: max_singular_value(&sys.d.map(|v| C64::new(v, 0.0))),
        omega_rad_s: f64::INFINITY,
    };
    let dc = ev.sigma_max(0.0);
    if dc > best.norm {
        best = NormResult {
            norm: dc,
            omega_rad_s: 0.0,
        };
    }
    // Local maxima of the grid, largest first.
    let mut peaks: Vec<usize> = (0..w.len())
        .filter(|&i| (i == 0 || vals[i] >= vals[i - 1]) && (i + 1 == w.len() || vals[i] >= vals[i + 1]))
        .collect();
    peaks.sort_by(|&a, &b| vals[b].total_cmp(&vals[a]));
    peaks.truncate(opts.refine_peaks.max(1));
    for &i in &peaks {
        if vals[i] > best.norm {
            best = NormResult {
                norm: vals[i],
                omega_rad_s: w[i],
            };
        }
        // Golden section on log ω in [w_{i−1}, w_{i+1}].
        let (mut a, mut b) = (w[i.saturating_sub(1)].ln(), w[(i + 1).min(w.len() - 1)].ln());
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let mut x1 = b - r * (b - a);
        let mut x2 = a + r * (b - a);
        let mut f1 = ev.sigma_max(x1.exp());
        let mut f2 = ev.sigma_max(x2.exp());
        for _ in 0..opts.refine_iterations {
            if f1 > f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - r * (b - a);
                f1 = ev.sigma_max(x1.exp());
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + r * (b - a);
                f2 = ev.sigma_max(x2.exp());
            }
        }
        for (f, x) in [(f1, x1), (f2, x2)] {
            if f > best.norm {
                best = NormResult {
                    norm: f,
                    omega_rad_s: x.exp(),
                };
            }
        }
    }
    Ok(best)
}

/// Frequencies ω ≥ 0 where σ̄(sys(jω)) = γ: the imaginary-axis eigenvalues of the Hamiltonian
///   H(γ) = [A + B R⁻¹ Dᵀ C,  B R⁻¹ Bᵀ;  −Cᵀ (I + D R⁻¹ Dᵀ) C,  −(A + B R⁻¹ Dᵀ C)ᵀ],  R = γ²I − DᵀD
/// (Boyd, Balakrishnan & Kabamba 1989). For a stable system with σ̄(D) < γ, none ⇔ ‖sys‖∞ < γ.
pub fn level_crossings(sys: &StateSpace, gamma: f64) -> Result<Vec<f64>, NormError> {
    let n = sys.n_states();
    let m = sys.n_inputs();
    if n == 0 {
        return Ok(vec![]);
    }
    let mut r = -(sys.d.transpose() * &sys.d);
    for i in 0..m {
        r[(i, i)] += gamma * gamma;
    }
    let Some(ri) = r.try_inverse() else {
        return Ok(vec![f64::INFINITY]);
    };
    let f = &sys.a + &sys.b * &ri * sys.d.transpose() * &sys.c;
    let g = &sys.b * &ri * sys.b.transpose();
    let p = sys.n_outputs();
    let q = sys.c.transpose() * (DMatrix::identity(p, p) + &sys.d * &ri * sys.d.transpose()) * &sys.c;
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(&f);
    h.view_mut((0, n), (n, n)).copy_from(&g);
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-f.transpose()));
    let ev = crate::linalg::eigenvalues(&h, "closed-loop Hamiltonian")?;
    let mut w: Vec<f64> = ev
        .iter()
        .filter(|z| z.im >= 0.0 && z.re.abs() <= 1e-7 * z.norm().max(1.0))
        .map(|z| z.im)
        .collect();
    w.sort_by(|a, b| a.total_cmp(b));
    Ok(w)
}

/// ‖sys‖∞ certified by the Hamiltonian test (Bruinsma & Steinbuch 1990): start from the sweep's
/// value, test H at that level × (1 + rel_tol); every crossing found raises the level to the
/// largest σ̄ at the crossings and their midpoints, until none is left (or the level stops
/// rising, which means the remaining crossings are rounding). Bounded by 30 rounds.
pub fn hinf_norm_certified(sys: &StateSpace, opts: &NormOptions, rel_tol: f64) -> Result<NormResult, NormError> {
    let mut best = hinf_norm(sys, opts)?;
    let mut ev = FrequencyEvaluator::new(sys);
    for _ in 0..30 {
        let w = level_crossings(sys, best.norm * (1.0 + rel_tol))?;
        if w.is_empty() {
            return Ok(best);
        }
        let mut cand: Vec<f64> = w.iter().copied().filter(|x| x.is_finite()).collect();
        cand.extend(w.windows(2).filter(|p| p[1].is_finite()).map(|p| 0.5 * (p[0] + p[1])));
        let before = best.norm;
        for om in cand {
            let v = ev.sigma_max(om);
            if v.is_nan() {
                return Err(NormError::NotFinite(om));
            }
            if v > best.norm {
                best = NormResult {
                    norm: v,
                    omega_rad_s: om,
                };
            }
        }
        if best.norm <= before * (1.0 + 0.5 * rel_tol) {
            return Ok(best);
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resonance_peak_matches_closed_form() {
        // ω_n² / (s² + 2ζω_n s + ω_n²): peak 1/(2ζ√(1−ζ²)) at ω_n√(1−2ζ²).
        let (wn, z) = (50.0, 0.003);
        let sys = StateSpace {
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -wn * wn, -2.0 * z * wn]),
            b: DMatrix::from_row_slice(2, 1, &[0.0, wn * wn]),
            c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            d: DMatrix::zeros(1, 1),
        };
        let r = hinf_norm(&sys, &NormOptions::default()).unwrap();
        let want = 1.0 / (2.0 * z * (1.0 - z * z).sqrt());
        assert!((r.norm - want).abs() < 1e-6 * want, "{} vs {want}", r.norm);
        assert!((r.omega_rad_s - wn * (1.0 - 2.0 * z * z).sqrt()).abs() < 1e-3);
        // The Hamiltonian test: no crossing just above the peak, two just below it (either side of it).
        assert!(level_crossings(&sys, want * (1.0 + 1e-6)).unwrap().is_empty());
        let w = level_crossings(&sys, want * (1.0 - 1e-3)).unwrap();
        let wp = wn * (1.0 - 2.0 * z * z).sqrt();
        assert!(w.len() == 2 && w[0] < wp && wp < w[1], "{w:?}");
        // A coarse sweep (one point per decade) misses the peak; the certified norm finds it.
        let coarse = NormOptions {
            points_per_decade: 1,
            refine_peaks: 1,
            refine_iterations: 0,
        };
        let sys_off = StateSpace {
            a: DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -wn * wn, -2.0 * z * wn, 0.0, 0.0, 0.0, -1e-3]),
            b: DMatrix::from_row_slice(3, 1, &[0.0, wn * wn, 1.0]),
            c: DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
            d: DMatrix::zeros(1, 1),
        };
        let c = hinf_norm_certified(&sys_off, &coarse, 1e-9).unwrap();
        assert!((c.norm - want).abs() < 1e-6 * want, "{} vs {want}", c.norm);
    }

    #[test]
    fn nan_in_the_system_is_an_error_not_a_hang() {
        let mut a = DMatrix::from_row_slice(2, 2, &[-1.0, 2.0, -3.0, -0.5]);
        a[(1, 0)] = f64::NAN;
        let sys = StateSpace {
            a,
            b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            d: DMatrix::zeros(1, 1),
        };
        assert!(matches!(
            hinf_norm(&sys, &NormOptions::default()),
            Err(NormError::Eigen(_))
        ));
    }

    #[test]
    fn hessenberg_evaluation_matches_dense_solve() {
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.5, -3.0, -0.2, 1.0, 0.4, -1.0, -2.0]);
        let sys = StateSpace {
            a,
            b: DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.5, 1.0, -1.0, 2.0]),
            c: DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 2.0, -1.0]),
            d: DMatrix::from_row_slice(2, 2, &[0.1, 0.0, 0.0, 0.2]),
        };
        let mut ev = FrequencyEvaluator::new(&sys);
        for om in [0.0, 0.7, 3.0, 40.0] {
            let s = C64::new(0.0, om);
            let fast = ev.eval(s).unwrap();
            let slow = sys.eval(s).unwrap();
            assert!((fast - slow).norm() < 1e-12);
        }
    }
}
