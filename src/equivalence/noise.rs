//! Mode-shape error of the loop (paper Sect. 4.2, Fig. 9): Φ̂_j = Φ_j ∘ (1 + ε N), N element-wise standard
//! normal, seeded. ε is relative to each element's own value (a 10 % error is ε = 0.1).

use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Φ_j (j × m) with each element perturbed by a relative Gaussian error of standard deviation `epsilon`.
pub fn perturbed_shapes(phi_j: &DMatrix<f64>, epsilon: f64, seed: u64) -> DMatrix<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = phi_j.clone();
    // column-major walk: the same seed perturbs the same element the same way whatever j is
    for v in out.iter_mut() {
        let n: f64 = StandardNormal.sample(&mut rng);
        *v *= 1.0 + epsilon * n;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_relative_error_has_the_asked_spread_and_is_seeded() {
        let phi = DMatrix::from_element(100, 50, 2.0);
        let a = perturbed_shapes(&phi, 0.1, 7);
        assert_eq!(a, perturbed_shapes(&phi, 0.1, 7));
        assert_ne!(a, perturbed_shapes(&phi, 0.1, 8));
        let rel: Vec<f64> = a.iter().map(|v| v / 2.0 - 1.0).collect();
        let mean = rel.iter().sum::<f64>() / rel.len() as f64;
        let sd = (rel.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / rel.len() as f64).sqrt();
        // 5000 samples: the sample sd is within 3 % of 0.1 and the mean within 3 standard errors of 0
        assert!((sd - 0.1).abs() < 0.003, "{sd}");
        assert!(mean.abs() < 3.0 * 0.1 / (5000f64).sqrt(), "{mean}");
        assert_eq!(perturbed_shapes(&phi, 0.0, 3), phi);
    }
}
