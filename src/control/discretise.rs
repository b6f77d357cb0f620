//! Discretisation of the controller at the loop rate.
//!
//! Tustin with prewarping at ω_p: s = α (z − 1)/(z + 1), α = ω_p / tan(ω_p T/2) (α = 2/T without
//! prewarping), so the discrete response equals the continuous one exactly at ω_p. In balanced form,
//! with M = (αI − A)⁻¹:  A_d = M(αI + A), B_d = √(2α) M B, C_d = √(2α) C M, D_d = D + C M B.
//! ZOH: exact for inputs held over the step (the rig's own discretisation, Van Loan's exponential).

use super::ss::StateSpace;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    Tustin,
    Zoh,
}

/// x_{k+1} = A x_k + B e_k, u_k = C x_k + D e_k at step `step_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiscreteController {
    pub step_s: f64,
    pub method: Method,
    /// Prewarping frequency (Tustin), Hz.
    pub prewarp_hz: Option<f64>,
    pub ss: StateSpace,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DiscretiseError {
    #[error("sample time {0} s must be finite and > 0")]
    BadStep(f64),
    #[error("prewarp frequency {prewarp_hz} Hz must be finite, > 0 and below the Nyquist frequency {nyquist_hz} Hz")]
    BadPrewarp { prewarp_hz: f64, nyquist_hz: f64 },
    #[error("αI − A is singular (a controller pole at s = α = {alpha:e}): change the sample time")]
    Singular { alpha: f64 },
    #[error("ZOH: {0}")]
    Zoh(String),
}

pub fn discretise(
    k: &StateSpace,
    step_s: f64,
    method: Method,
    prewarp_hz: Option<f64>,
) -> Result<DiscreteController, DiscretiseError> {
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(DiscretiseError::BadStep(step_s));
    }
    let ss = match method {
        Method::Tustin => {
            let alpha = match prewarp_hz {
                Some(f) => {
                    let nyq = 0.5 / step_s;
                    if !(f.is_finite() && f > 0.0 && f < nyq) {
                        return Err(DiscretiseError::BadPrewarp {
                            prewarp_hz: f,
                            nyquist_hz: nyq,
                        });
                    }
                    let w = 2.0 * std::f64::consts::PI * f;
                    w / (w * step_s / 2.0).tan()
                }
                None => 2.0 / step_s,
            };
            let n = k.n_states();
            let ai = DMatrix::identity(n, n) * alpha;
            let m = (&ai - &k.a).try_inverse().ok_or(DiscretiseError::Singular { alpha })?;
            let r = (2.0 * alpha).sqrt();
            StateSpace {
                a: &m * (&ai + &k.a),
                b: &m * &k.b * r,
                c: &k.c * &m * r,
                d: &k.d + &k.c * &m * &k.b,
            }
        }
        Method::Zoh => {
            let d =
                crate::rig::discrete::zoh(&k.a, &k.b, &k.c, step_s).map_err(|e| DiscretiseError::Zoh(e.to_string()))?;
            StateSpace {
                a: d.ad,
                b: d.bd,
                c: d.c,
                d: k.d.clone(),
            }
        }
    };
    Ok(DiscreteController {
        step_s,
        method,
        prewarp_hz: if method == Method::Tustin { prewarp_hz } else { None },
        ss,
    })
}

impl DiscreteController {
    /// Frequency response at `freq_hz`: C (e^{jωT} I − A)⁻¹ B + D.
    pub fn response(&self, freq_hz: f64) -> Option<DMatrix<nalgebra::Complex<f64>>> {
        let z = nalgebra::Complex::from_polar(1.0, 2.0 * std::f64::consts::PI * freq_hz * self.step_s);
        self.ss.eval(z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    #[test]
    fn prewarped_tustin_is_exact_at_the_prewarp_frequency() {
        // K(s) = 100 / (s² + 2 s + 3000)
        let k = super::super::weights::transfer_function(&[100.0], &[1.0, 2.0, 3000.0]).unwrap();
        let h = 1e-3;
        let d = discretise(&k, h, Method::Tustin, Some(10.0)).unwrap();
        let w = 2.0 * std::f64::consts::PI * 10.0;
        let kc = k.eval(Complex::new(0.0, w)).unwrap()[(0, 0)];
        let kd = d.response(10.0).unwrap()[(0, 0)];
        assert!((kc - kd).norm() < 1e-10 * kc.norm(), "{kc} vs {kd}");
        // Away from it, Tustin's frequency warping shows (but stays close at 10 Hz · 2).
        let kd20 = d.response(20.0).unwrap()[(0, 0)];
        let kc20 = k.eval(Complex::new(0.0, 2.0 * w)).unwrap()[(0, 0)];
        assert!((kc20 - kd20).norm() < 0.01 * kc20.norm());
    }

    #[test]
    fn zoh_of_first_order_matches_closed_form() {
        let k = super::super::weights::transfer_function(&[2.0], &[1.0, 3.0]).unwrap();
        let d = discretise(&k, 0.1, Method::Zoh, None).unwrap();
        assert!((d.ss.a[(0, 0)] - (-0.3f64).exp()).abs() < 1e-14);
        let gain = (d.ss.c[(0, 0)] * d.ss.b[(0, 0)]) / (1.0 - d.ss.a[(0, 0)]);
        assert!((gain - 2.0 / 3.0).abs() < 1e-12); // DC gain preserved
    }
}
