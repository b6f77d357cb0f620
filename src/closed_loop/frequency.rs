//! The loop's signal path in the frequency domain, for the exact (RFA-free) frequency-domain answer: the
//! applied forces f = H(ω) f_ref with H = e^{−iωτ} · band limit · extrapolation · (T(iω) of the force loop
//! when the exciters are real). With real exciters the applied force is exactly T(iω) f_ref (the rig has no
//! other input), so the continuation with T(iω) is what the force-tracking error explains.

use super::blocks::{band_limit_response, extrapolation_response};
use super::linear::SignalPath;
use crate::aero::C64;
use crate::dwt_flutter::{FlutterPoint, Truth};
use crate::equivalence::Equivalence;
use crate::lti::StateSpace;
use nalgebra::DMatrix;

/// The path's scalar part at ω: e^{−iωτ} · band limit · extrapolation (the same on every channel).
pub fn scalar_response(path: &SignalPath, omega: f64) -> C64 {
    let mut scalar = C64::from_polar(1.0, -omega * path.delay_s);
    if let Some(fc) = path.band_limit_hz {
        scalar *= band_limit_response(fc, omega);
    }
    if path.compensation_s != 0.0 {
        scalar *= extrapolation_response(path.compensation_s, omega);
    }
    scalar
}

/// H(ω) (j × j) of the signal path, with the tracking T(iω) = (I + G K)⁻¹ G K of the force loop (G: voltages
/// → forces of the rig, K: the continuous controller) when given.
pub fn path_response(
    path: &SignalPath,
    j: usize,
    tracking: Option<(&StateSpace, &StateSpace)>,
    omega: f64,
) -> DMatrix<C64> {
    let scalar = scalar_response(path, omega);
    let base = match tracking {
        Some((g, k)) => {
            let f_hz = omega / (2.0 * std::f64::consts::PI);
            crate::control::loops::responses(g, k, &[f_hz])
                .pop()
                .flatten()
                .map(|r| r.t)
                .unwrap_or_else(|| DMatrix::from_element(j, j, C64::new(f64::NAN, f64::NAN)))
        }
        None => DMatrix::identity(j, j),
    };
    base * scalar
}

/// The loop's neutral point by continuation from the truth's flutter point through the whole path.
pub fn onset(
    truth: &Truth,
    eq: &Equivalence,
    path: &SignalPath,
    tracking: Option<(&StateSpace, &StateSpace)>,
) -> Option<FlutterPoint> {
    let j = eq.n_points;
    let h = |omega: f64| path_response(path, j, tracking, omega);
    truth.solver().dwt_point_path(truth.start, eq, &h)
}
