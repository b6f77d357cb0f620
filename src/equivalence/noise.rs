//! Mode-shape error of the loop (paper Sect. 4.2, Fig. 9): Φ̂_j = Φ_j ∘ (1 + ε N), N element-wise standard
//! normal, seeded. ε is relative to each element's own value (a 10 % error is ε = 0.1).

use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Φ_j (j × m, row r the point at node `node_ids[r]`) with each element perturbed by a relative Gaussian
/// error of standard deviation `epsilon`. Each point's draws are keyed by its node id, not its row: the same
/// seed perturbs node 91's shape the same way whether the points are [91, 100, 21] or [21, 91, 100], so
/// a placement's noisy answer does not depend on the order its nodes are listed in. Column c is mode c.
pub fn perturbed_shapes_at(phi_j: &DMatrix<f64>, node_ids: &[u32], epsilon: f64, seed: u64) -> DMatrix<f64> {
    debug_assert_eq!(node_ids.len(), phi_j.nrows(), "one node id per row of Φ_j");
    let mut out = phi_j.clone();
    for (r, &id) in node_ids.iter().enumerate() {
        // one stream per (seed, node): ChaCha's 64-bit stream id is the node id
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(u64::from(id));
        for c in 0..out.ncols() {
            let n: f64 = StandardNormal.sample(&mut rng);
            out[(r, c)] *= 1.0 + epsilon * n;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_follow_the_node_not_its_row() {
        let phi = DMatrix::from_fn(3, 4, |r, c| 1.0 + r as f64 + 0.1 * c as f64);
        let a = perturbed_shapes_at(&phi, &[91, 100, 21], 0.1, 5);
        // the same nodes listed in another order: the rows move with their nodes
        let order = [2, 0, 1];
        let phi_b = phi.select_rows(&order);
        let b = perturbed_shapes_at(&phi_b, &[21, 91, 100], 0.1, 5);
        assert_eq!(b, a.select_rows(&order));
        // and a node's draw does not depend on which other nodes are there
        let c = perturbed_shapes_at(&phi.rows(0, 1).into_owned(), &[91], 0.1, 5);
        assert_eq!(c.row(0), a.row(0));
        assert_ne!(a, perturbed_shapes_at(&phi, &[91, 100, 21], 0.1, 6));
    }

    #[test]
    fn the_relative_error_has_the_asked_spread_and_is_seeded() {
        let phi = DMatrix::from_element(100, 50, 2.0);
        let ids: Vec<u32> = (1..=100).collect();
        let a = perturbed_shapes_at(&phi, &ids, 0.1, 7);
        assert_eq!(a, perturbed_shapes_at(&phi, &ids, 0.1, 7));
        assert_ne!(a, perturbed_shapes_at(&phi, &ids, 0.1, 8));
        let rel: Vec<f64> = a.iter().map(|v| v / 2.0 - 1.0).collect();
        let mean = rel.iter().sum::<f64>() / rel.len() as f64;
        let sd = (rel.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / rel.len() as f64).sqrt();
        // 5000 samples: the sample sd is within 3 % of 0.1 and the mean within 3 standard errors of 0
        assert!((sd - 0.1).abs() < 0.003, "{sd}");
        assert!(mean.abs() < 3.0 * 0.1 / (5000f64).sqrt(), "{mean}");
        assert_eq!(perturbed_shapes_at(&phi, &ids, 0.0, 3), phi);
    }
}
