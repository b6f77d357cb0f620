//! Scalar spring: k (x_a − x_b)² / 2 between two DOFs, or k x_a² / 2 to ground.
//! K contributions: K_aa += k, K_bb += k, K_ab = K_ba −= k.

/// (row, col, value) entries over global DOF numbers.
pub fn entries(a: usize, b: Option<usize>, k: f64) -> Vec<(usize, usize, f64)> {
    match b {
        None => vec![(a, a, k)],
        Some(b) => vec![(a, a, k), (b, b, k), (a, b, -k), (b, a, -k)],
    }
}
