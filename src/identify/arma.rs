//! Autoregressive model of the point responses (Torii and Matsuzaki's ARMA route to the discrete-time
//! flutter margin, J. Aircraft 2001): one AR polynomial shared by every point (the response's poles are the
//! system's, whichever point sees them), fitted by least squares; its roots are the discrete poles. A long
//! AR stands in for the ARMA model's AR part (the moving average of the forcing and the sensor noise is
//! absorbed by the extra order).

use super::record::PointRecord;
use super::{invalid, IdentifyError};
use nalgebra::{Complex, DMatrix, DVector};

/// The AR(n) coefficients a₁..a_n of y_t = Σ a_k y_{t−k} + e_t, pooled over the points, and the roots of
/// z^n − a₁z^{n−1} − ... − a_n.
pub fn fit(rec: &PointRecord, order: usize) -> Result<(Vec<f64>, Vec<Complex<f64>>), IdentifyError> {
    let j = rec.n_points;
    let n = rec.n_samples();
    if order == 0 || n <= 2 * order {
        return Err(invalid(
            "record",
            format!("{n} samples"),
            format!("too short for an AR model of order {order}"),
        ));
    }
    // normal equations accumulated point by point (each point scaled to unit RMS: the weak points count too)
    let mut ata = DMatrix::<f64>::zeros(order, order);
    let mut atb = DVector::<f64>::zeros(order);
    for p in 0..j {
        let y: Vec<f64> = rec.data.iter().skip(p).step_by(j).cloned().collect();
        let rms = (y.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        if rms == 0.0 {
            continue;
        }
        let y: Vec<f64> = y.iter().map(|v| v / rms).collect();
        for t in order..n {
            for a in 0..order {
                let ya = y[t - 1 - a];
                atb[a] += ya * y[t];
                for b in a..order {
                    ata[(a, b)] += ya * y[t - 1 - b];
                }
            }
        }
    }
    for a in 0..order {
        for b in 0..a {
            ata[(a, b)] = ata[(b, a)];
        }
    }
    let coef = ata
        .clone()
        .cholesky()
        .map(|c| c.solve(&atb))
        .or_else(|| ata.lu().solve(&atb))
        .ok_or_else(|| IdentifyError::Numerical("the AR normal equations are singular (a zero record?)".into()))?;
    let mut companion = DMatrix::<f64>::zeros(order, order);
    for k in 0..order {
        companion[(0, k)] = coef[k];
    }
    for k in 1..order {
        companion[(k, k - 1)] = 1.0;
    }
    // bounded and NaN-checked (crate::linalg): nalgebra's own iteration spins forever on a NaN
    let roots = crate::linalg::eigenvalues(&companion, "the AR model's companion matrix")
        .map_err(|e| IdentifyError::Numerical(e.to_string()))?;
    Ok((coef.iter().cloned().collect(), roots))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An exactly AR(4) sequence (two damped sinusoids) returns its four poles.
    #[test]
    fn ar_roots_of_two_damped_sinusoids_are_their_poles() {
        let z = [Complex::from_polar(0.98, 0.2), Complex::from_polar(0.95, 0.7)];
        let data: Vec<f64> = (0..400).map(|k| z[0].powi(k).re + 0.7 * z[1].powi(k).im).collect();
        let rec = PointRecord::new(1.0, 1, data).unwrap();
        let (_, roots) = fit(&rec, 4).unwrap();
        for zi in z {
            let best = roots.iter().map(|r| (r - zi).norm()).fold(f64::INFINITY, f64::min);
            assert!(best < 1e-8, "{zi} not in {roots:?}");
        }
    }
}
