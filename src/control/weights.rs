//! Mixed-sensitivity weights (eq 18): W_P on the tracking error, W_U on the control voltage, W_G
//! on the force (complementary sensitivity). Each channel's weight is a SISO transfer function
//! described by plain data; the MIMO weight is their block-diagonal stack.
//! Defaults are Sect. 4.3: W_P an 8th-order Butterworth band-pass 5-20 Hz with gain 10,
//! W_U = 0.05, W_G = 0.1.

use super::butterworth;
use super::ss::StateSpace;
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WeightKind {
    /// A constant gain `gain`.
    Constant,
    /// Butterworth band-pass of total order `order` over `band_hz` with passband gain `gain`.
    ButterworthBandpass,
    /// A rational transfer function `num(s)/den(s)`, coefficients highest power first, s in rad/s.
    TransferFunction,
}

/// One channel's weight as written in a case file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeightSpec {
    pub kind: WeightKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_hz: Option<[f64; 2]>,
    /// Move the band so its geometric centre sits here, keeping the ratio high/low (e.g. the
    /// structure's flutter frequency).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_hz: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub num: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub den: Option<Vec<f64>>,
}

/// What is wrong with a weight: the field (relative to the weight), its value and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {reason}")]
pub struct WeightError {
    pub field: &'static str,
    pub value: String,
    pub reason: String,
}

fn werr(field: &'static str, value: impl std::fmt::Debug, reason: impl Into<String>) -> WeightError {
    WeightError {
        field,
        value: format!("{value:?}"),
        reason: reason.into(),
    }
}

impl WeightSpec {
    pub fn constant(gain: f64) -> Self {
        WeightSpec {
            kind: WeightKind::Constant,
            gain: Some(gain),
            order: None,
            band_hz: None,
            centre_hz: None,
            num: None,
            den: None,
        }
    }

    /// Sect. 4.3's W_P.
    pub fn paper_performance() -> Self {
        WeightSpec {
            kind: WeightKind::ButterworthBandpass,
            gain: Some(10.0),
            order: Some(8),
            band_hz: Some([5.0, 20.0]),
            centre_hz: None,
            num: None,
            den: None,
        }
    }

    pub fn paper_control() -> Self {
        Self::constant(0.05)
    }

    pub fn paper_force() -> Self {
        Self::constant(0.1)
    }

    /// The band actually used: `band_hz` moved to `centre_hz` if given.
    pub fn effective_band_hz(&self) -> [f64; 2] {
        let [lo, hi] = self.band_hz.unwrap_or([5.0, 20.0]);
        match self.centre_hz {
            Some(fc) => {
                let r = (hi / lo).sqrt();
                [fc / r, fc * r]
            }
            None => [lo, hi],
        }
    }

    /// Fields that do not belong to the kind are an error, not silently ignored.
    fn only(&self, allowed: &[&str]) -> Result<(), WeightError> {
        let present = [
            ("gain", self.gain.is_some()),
            ("order", self.order.is_some()),
            ("band_hz", self.band_hz.is_some()),
            ("centre_hz", self.centre_hz.is_some()),
            ("num", self.num.is_some()),
            ("den", self.den.is_some()),
        ];
        for (name, is) in present {
            if is && !allowed.contains(&name) {
                let field: &'static str = name;
                return Err(werr(
                    field,
                    "(set)",
                    format!(
                        "does not apply to kind = {:?} (allowed: {})",
                        self.kind,
                        allowed.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The weight as a stable SISO state space, or what is wrong with the data.
    pub fn realise(&self) -> Result<StateSpace, WeightError> {
        match self.kind {
            WeightKind::Constant => {
                self.only(&["gain"])?;
                let g = self
                    .gain
                    .ok_or_else(|| werr("gain", "missing", "a constant weight needs a gain"))?;
                if !(g.is_finite() && g > 0.0) {
                    return Err(werr("gain", g, "must be finite and > 0"));
                }
                Ok(StateSpace::gain(DMatrix::from_element(1, 1, g)))
            }
            WeightKind::ButterworthBandpass => {
                self.only(&["gain", "order", "band_hz", "centre_hz"])?;
                let g = self.gain.unwrap_or(10.0);
                if !(g.is_finite() && g > 0.0) {
                    return Err(werr("gain", g, "must be finite and > 0"));
                }
                let order = self.order.unwrap_or(8);
                if order < 2 || !order.is_multiple_of(2) || order > 40 {
                    return Err(werr(
                        "order",
                        order,
                        "must be even, 2..=40 (band-pass order = twice the prototype's)",
                    ));
                }
                if let Some([lo, hi]) = self.band_hz {
                    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
                        return Err(werr("band_hz", [lo, hi], "must be [low, high] with 0 < low < high"));
                    }
                }
                if let Some(fc) = self.centre_hz {
                    if !(fc.is_finite() && fc > 0.0) {
                        return Err(werr("centre_hz", fc, "must be finite and > 0"));
                    }
                }
                let [lo, hi] = self.effective_band_hz();
                butterworth::bandpass(order, lo, hi, g).map_err(|r| werr("band_hz", [lo, hi], r))
            }
            WeightKind::TransferFunction => {
                self.only(&["num", "den"])?;
                let num = self
                    .num
                    .as_ref()
                    .ok_or_else(|| werr("num", "missing", "give num = [..] (highest power first)"))?;
                let den = self
                    .den
                    .as_ref()
                    .ok_or_else(|| werr("den", "missing", "give den = [..] (highest power first)"))?;
                transfer_function(num, den)
            }
        }
    }
}

/// Observable canonical realisation of num(s)/den(s) after checking it is proper and stable.
pub fn transfer_function(num: &[f64], den: &[f64]) -> Result<StateSpace, WeightError> {
    if num.iter().chain(den).any(|v| !v.is_finite()) {
        return Err(werr("num", num, "coefficients must be finite"));
    }
    let den: Vec<f64> = den.iter().copied().skip_while(|v| *v == 0.0).collect();
    let num: Vec<f64> = num.iter().copied().skip_while(|v| *v == 0.0).collect();
    if den.is_empty() {
        return Err(werr("den", den, "must not be all zero"));
    }
    if num.is_empty() {
        return Err(werr(
            "num",
            num,
            "a zero weight removes that objective; give it a small gain instead",
        ));
    }
    if num.len() > den.len() {
        return Err(werr(
            "num",
            &num,
            format!(
                "degree {} exceeds the denominator's {}: the weight must be proper",
                num.len() - 1,
                den.len() - 1
            ),
        ));
    }
    let n = den.len() - 1;
    let a0 = den[0];
    let d: Vec<f64> = den.iter().map(|v| v / a0).collect();
    let mut b: Vec<f64> = vec![0.0; n + 1];
    for (i, v) in num.iter().enumerate() {
        b[n + 1 - num.len() + i] = v / a0;
    }
    if n == 0 {
        return Ok(StateSpace::gain(DMatrix::from_element(1, 1, b[0])));
    }
    // ẋ = A x + B u, y = C x + D u with A the transposed companion of den (observable form).
    let dd = b[0];
    let mut a = DMatrix::zeros(n, n);
    let mut bm = DMatrix::zeros(n, 1);
    for i in 0..n {
        a[(i, 0)] = -d[i + 1];
        if i + 1 < n {
            a[(i, i + 1)] = 1.0;
        }
        bm[(i, 0)] = b[i + 1] - d[i + 1] * dd;
    }
    let mut c = DMatrix::zeros(1, n);
    c[(0, 0)] = 1.0;
    let sys = StateSpace {
        a,
        b: bm,
        c,
        d: DMatrix::from_element(1, 1, dd),
    };
    let poles = crate::linalg::eigenvalues(&sys.a, "weight denominator companion matrix")
        .map_err(|e| werr("den", &den, e.to_string()))?;
    let scale = poles.iter().map(|z| z.norm()).fold(1e-12, f64::max);
    for z in poles.iter() {
        if z.re.abs() <= 1e-9 * scale {
            return Err(werr(
                "den",
                &den,
                format!(
                    "the weight has a pole on the imaginary axis at s = {:.4}{:+.4}i: the augmented plant is then not \
                     stabilisable; move it into the left half-plane (e.g. s + 0.01·ω instead of s)",
                    z.re, z.im
                ),
            ));
        }
        if z.re > 0.0 {
            return Err(werr(
                "den",
                &den,
                format!(
                    "the weight is unstable (pole at s = {:.4}{:+.4}i): weights must be stable; flip the sign of that \
                     pole's real part",
                    z.re, z.im
                ),
            ));
        }
    }
    Ok(sys)
}

/// Block-diagonal stack of one SISO weight per channel.
pub fn diagonal(channels: &[StateSpace]) -> StateSpace {
    let mut it = channels.iter();
    let first = it
        .next()
        .cloned()
        .unwrap_or_else(|| StateSpace::gain(DMatrix::zeros(0, 0)));
    it.fold(first, |acc, w| acc.append(w))
}

/// |W(jω)| of a SISO weight.
pub fn magnitude(w: &StateSpace, omega: f64) -> f64 {
    w.eval(Complex::new(0.0, omega))
        .map(|h| h[(0, 0)].norm())
        .unwrap_or(f64::INFINITY)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transfer_function_matches_its_polynomials() {
        // (2s + 3) / (s² + 4s + 5) at s = 1 + 2i.
        let sys = transfer_function(&[2.0, 3.0], &[1.0, 4.0, 5.0]).unwrap();
        let s = Complex::new(1.0, 2.0);
        let want = (s * 2.0 + 3.0) / (s * s + s * 4.0 + 5.0);
        assert!((sys.eval(s).unwrap()[(0, 0)] - want).norm() < 1e-12);
        // Biproper: (s + 1)/(s + 10) has D = 1.
        let sys = transfer_function(&[1.0, 1.0], &[1.0, 10.0]).unwrap();
        assert!((sys.d[(0, 0)] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn unstable_and_marginal_weights_are_rejected_with_the_field() {
        let e = transfer_function(&[1.0], &[1.0, -2.0]).unwrap_err();
        assert_eq!(e.field, "den");
        assert!(e.reason.contains("unstable"), "{e}");
        let e = transfer_function(&[1.0], &[1.0, 0.0]).unwrap_err();
        assert!(e.reason.contains("imaginary axis"), "{e}");
        let e = transfer_function(&[1.0, 0.0, 0.0], &[1.0, 1.0]).unwrap_err();
        assert_eq!(e.field, "num");
    }

    #[test]
    fn paper_weights_and_band_centring() {
        let wp = WeightSpec::paper_performance().realise().unwrap();
        assert_eq!(wp.n_states(), 8);
        let w0 = 2.0 * std::f64::consts::PI * 10.0;
        assert!((magnitude(&wp, w0) - 10.0).abs() < 1e-9);
        let mut s = WeightSpec::paper_performance();
        s.centre_hz = Some(30.0);
        let [lo, hi] = s.effective_band_hz();
        assert!((lo - 15.0).abs() < 1e-12 && (hi - 60.0).abs() < 1e-12);
        let mut bad = WeightSpec::paper_control();
        bad.band_hz = Some([1.0, 2.0]);
        assert_eq!(bad.realise().unwrap_err().field, "band_hz");
    }
}
