//! The loop's first instability over every branch in the frequency domain when the force path depends on
//! frequency (a band limit, delay compensation, or the force loop of real exciters: f = H(ω) f_ref with
//! H = T(iω) of the coupled rig and its H∞ controller). The p-k method (Rodden's form, as `flutter::pk`) on
//!   Q_loop(ik, ω) = Φ_jᵀ H(ω) (Φ̂_jᵀ)⁺ Q_mm(ik) T,   ω = kV/b,
//! over the truth's velocities and every structural branch, so an instability of another branch than the
//! reference's is seen, which the continuation from the reference's neutral point (`point`) cannot see.
//!
//! With real exciters T(iω) = (I + G K)⁻¹ G K is the closed force loop of the whole rig (G: voltages → the
//! force on the structure, with M̃ = M̄ + Φ_mᵀ m Φ_m, the rods' damping and stiffness and the coils' back-EMF,
//! paper eqs 13-17), and the structure is driven by that force alone, so the neutral points of
//! det(Z(iω) − q∞ Q_loop) = 0 are those of the eigen and time loops (apart from their RFA and Padé delay).
//! Roots that start at the force loop's own poles (not on a structural branch) are not followed: the
//! eigenvalues beside this method see them, and `dwt loop` says when the two disagree.

use super::truth::Truth;
use crate::aero::C64;
use crate::equivalence::Equivalence;
use crate::flutter::atmosphere::Atmosphere;
use crate::flutter::crossings::crossings;
use crate::flutter::pk::quadratic;
use crate::flutter::result::{first_flutter, Crossing};
use crate::flutter::roots::{null_vector, quadratic_roots};
use crate::flutter::structure::Structure;
use crate::flutter::tracking::{sweep, RootProblem};
use crate::flutter::FlutterError;
use nalgebra::{DMatrix, DVector};

/// H(ω), j × j.
pub type PathResponse<'a> = &'a (dyn Fn(f64) -> DMatrix<C64> + Sync);

struct PathPk<'a> {
    truth: &'a Truth,
    st: &'a Structure,
    pt: DMatrix<C64>,
    fm: DMatrix<C64>,
    t: DMatrix<C64>,
    eq: &'a Equivalence,
    h: PathResponse<'a>,
    minv: DMatrix<f64>,
}

impl PathPk<'_> {
    /// Effective damping and stiffness at (V, ρ, k): C − q (b/V) Im Q / k, K − q Re Q (Q_I/k at k → 0 from
    /// a small k, where Q is nearly real).
    fn matrices(&self, v: f64, rho: f64, k: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let b = self.truth.gaf.b_ref_m;
        let q = 0.5 * rho * v * v;
        let k = k.max(1e-6 * self.truth.spline.k_range().1);
        let h = (self.h)(k * v / b);
        let qk = &self.pt * h * &self.fm * self.eq.q_mm(&self.truth.spline.value(k)) * &self.t;
        let c = &self.st.c - qk.map(|z| z.im / k) * (q * b / v);
        let kk = &self.st.k - qk.map(|z| z.re) * q;
        (c, kk)
    }

    fn k_of(&self, v: f64, s: C64) -> f64 {
        s.im.abs() * self.truth.gaf.b_ref_m / v
    }
}

impl RootProblem for PathPk<'_> {
    fn t(&self, v: f64, rho: f64, s: C64) -> (DMatrix<C64>, DMatrix<C64>) {
        let (c, k) = self.matrices(v, rho, self.k_of(v, s));
        let m = &self.st.m;
        let dt = DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| C64::from(2.0 * m[(i, j)]) * s + c[(i, j)]);
        (quadratic(m, &c, &k, s), dt)
    }

    fn candidates(&self, v: f64, rho: f64, hint: C64) -> Result<Vec<(C64, DVector<C64>)>, FlutterError> {
        let (c, k) = self.matrices(v, rho, self.k_of(v, hint));
        let roots =
            quadratic_roots(&self.minv, &c, &k).map_err(|e| crate::flutter::error::at_velocity(e, "loop p-k", v))?;
        Ok(roots
            .into_iter()
            .filter_map(|s| null_vector(&quadratic(&self.st.m, &c, &k, s)).map(|x| (s, x)))
            .collect())
    }

    fn k_in_list(&self, v: f64, s: C64) -> bool {
        self.truth.spline.in_range(self.k_of(v, s))
    }
}

/// What the p-k sweep of the loop with its force path found over the truth's velocities.
#[derive(Debug, Clone)]
pub struct PathOnset {
    /// The lowest stable → unstable flutter crossing over every branch.
    pub flutter: Option<Crossing>,
    /// Branches (1-based modes) already unstable at the first velocity.
    pub unstable_at_start: Vec<usize>,
    pub warnings: Vec<String>,
}

/// The p-k sweep of the loop of `eq` with the force path `h` (j × j) over the truth's velocity range.
pub fn first_instability(truth: &Truth, eq: &Equivalence, h: PathResponse<'_>) -> Result<PathOnset, FlutterError> {
    let st = &truth.st;
    let minv =
        st.m.clone()
            .try_inverse()
            .ok_or_else(|| crate::flutter::error::invalid("structure.mass", "M", "not invertible"))?;
    let p = PathPk {
        truth,
        st,
        pt: eq.phi_j.transpose().map(C64::from),
        fm: eq.force_map.map(C64::from),
        t: eq.t.map(C64::from),
        eq,
        h,
        minv,
    };
    let atm = Atmosphere::Fixed {
        density_kg_m3: truth.reference.density_kg_m3,
    };
    let v = &truth.settings.velocities_m_s;
    let sw = sweep(&p, st, v, &atm, &|_| {})?;
    let mut warnings = Vec::new();
    let mut cr = crossings(&p, st, &atm, &sw, truth.gaf.b_ref_m, &mut warnings);
    let br = crate::flutter::crossings::branches(&p, st, &sw, truth.gaf.b_ref_m);
    crate::flutter::crossings::drop_roundoff(st, &br, &mut cr, &mut warnings);
    // above round-off (an undamped structure's neutral modes are not unstable)
    let g_tol = crate::flutter::crossings::roundoff_g(st);
    let unstable_at_start = sw
        .roots
        .iter()
        .enumerate()
        .filter(|(_, r)| {
            r.first()
                .is_some_and(|r| r.converged && 2.0 * r.s.re > g_tol * r.s.im.abs())
        })
        .map(|(i, _)| i + 1)
        .collect();
    Ok(PathOnset {
        flutter: first_flutter(&cr),
        unstable_at_start,
        warnings,
    })
}
