//! Infinite-plate spline (Harder & Desmarais 1972): structural nodes → box points (normal
//! displacement and its streamwise slope), and box forces back to the nodes by the transpose
//! (virtual work). This is the G of paper eq 19.
//!
//! Per surface, in the surface's plane (ξ = x, s along the span direction):
//!   w(ξ, s) = a0 + a1 ξ + a2 s + Σ_i F_i r_i² ln r_i²,  Σ F_i = Σ ξ_i F_i = Σ s_i F_i = 0,
//! fitted to the nodes' normal displacements. Coordinates are divided by the spline's extent
//! first; the interpolant does not change (the r² ln L² term is absorbed by a0), only the
//! conditioning does.

use super::error::{invalid, AeroError};
use super::geometry::mesh::{AeroMesh, P3};
use nalgebra::{DMatrix, DVector};

/// Interpolation from nodal translations (3 per node: tx, ty, tz) to box normal displacements.
#[derive(Debug, Clone)]
pub struct SplineMatrices {
    /// Normal displacement at each box's load point (n_box × 3 n_node).
    pub load: DMatrix<f64>,
    /// Normal displacement at each box's collocation point.
    pub colloc: DMatrix<f64>,
    /// Streamwise slope ∂d/∂x at each collocation point.
    pub slope: DMatrix<f64>,
}

/// r² ln r² (0 at r = 0) and its ∂/∂ξ.
#[inline]
fn kernel(dx: f64, ds: f64) -> (f64, f64) {
    let r2 = dx * dx + ds * ds;
    if r2 <= 0.0 {
        return (0.0, 0.0);
    }
    let l = r2.ln();
    (r2 * l, 2.0 * dx * (l + 1.0))
}

/// Spline matrices of one planar point set: rows = targets, columns = nodes (values and ∂/∂ξ).
/// `ids` name the nodes in errors.
pub fn plate_spline(
    nodes: &[[f64; 2]],
    ids: &[u32],
    targets: &[[f64; 2]],
    field: &str,
) -> Result<(DMatrix<f64>, DMatrix<f64>), AeroError> {
    let n = nodes.len();
    if n < 3 {
        return Err(invalid(
            field,
            format!("{n} nodes"),
            "the plate spline needs at least 3 nodes",
        ));
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in nodes {
        for c in 0..2 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let l = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    if l.is_nan() || l <= 0.0 || !l.is_finite() {
        return Err(invalid(
            field,
            format!("{n} nodes"),
            "the spline nodes all lie at one point",
        ));
    }
    let sc = |p: &[f64; 2]| [(p[0] - lo[0]) / l, (p[1] - lo[1]) / l];
    let xs: Vec<[f64; 2]> = nodes.iter().map(sc).collect();
    for i in 0..n {
        for j in 0..i {
            let d2 = (xs[i][0] - xs[j][0]).powi(2) + (xs[i][1] - xs[j][1]).powi(2);
            if d2 < 1e-16 {
                return Err(invalid(
                    field,
                    format!("nodes {} and {}", ids[j], ids[i]),
                    "coincident spline nodes (same position in the surface plane): the spline is singular",
                ));
            }
        }
    }
    let m = n + 3;
    let mut s = DMatrix::<f64>::zeros(m, m);
    for i in 0..n {
        for j in 0..n {
            s[(i, j)] = kernel(xs[i][0] - xs[j][0], xs[i][1] - xs[j][1]).0;
        }
        for (c, v) in [1.0, xs[i][0], xs[i][1]].into_iter().enumerate() {
            s[(i, n + c)] = v;
            s[(n + c, i)] = v;
        }
    }
    // Bᵀ: one column per target, for values and for ξ-derivatives.
    let nt = targets.len();
    let mut bt = DMatrix::<f64>::zeros(m, 2 * nt);
    for (t, p) in targets.iter().enumerate() {
        let q = sc(p);
        for i in 0..n {
            let (v, d) = kernel(q[0] - xs[i][0], q[1] - xs[i][1]);
            bt[(i, t)] = v;
            bt[(i, nt + t)] = d / l; // d/dx = (1/L) d/dξ̂
        }
        bt[(n, t)] = 1.0;
        bt[(n + 1, t)] = q[0];
        bt[(n + 2, t)] = q[1];
        bt[(n + 1, nt + t)] = 1.0 / l;
    }
    let lu = s.lu();
    let x = lu.solve(&bt).ok_or_else(|| {
        invalid(
            field,
            format!("{n} nodes"),
            "the spline system is singular (are all nodes on one line?)",
        )
    })?;
    if x.iter().any(|v| !v.is_finite()) || !x.iter().all(|v| v.abs() < 1e12) {
        return Err(invalid(
            field,
            format!("{n} nodes"),
            "the spline system is singular (are all nodes on one line?)",
        ));
    }
    // G = B S⁻¹ restricted to the node columns: Gᵀ = (S⁻¹ Bᵀ)[..n, :]
    let g = x.rows(0, n).columns(0, nt).transpose();
    let gd = x.rows(0, n).columns(nt, nt).transpose();
    Ok((g, gd))
}

/// A node of the structural model: id and position.
#[derive(Debug, Clone, Copy)]
pub struct SplineNode {
    pub id: u32,
    pub pos: P3,
}

/// Spline matrices of a whole mesh. `node_sets[s]` lists the indices (into `nodes`) that the
/// spline of surface s uses.
pub fn mesh_spline(
    mesh: &AeroMesh,
    nodes: &[SplineNode],
    node_sets: &[Vec<usize>],
) -> Result<SplineMatrices, AeroError> {
    let nb = mesh.n_boxes();
    let nn = nodes.len();
    let mut load = DMatrix::zeros(nb, 3 * nn);
    let mut colloc = DMatrix::zeros(nb, 3 * nn);
    let mut slope = DMatrix::zeros(nb, 3 * nn);
    for (si, range) in mesh.surface_boxes.iter().enumerate() {
        let surf = &mesh.surfaces[si];
        let field = format!("surfaces[{}].spline_nodes", si + 1);
        let g = surf.dihedral_deg.to_radians();
        let (cg, sg) = (g.cos(), g.sin());
        let origin = surf.root_le_m;
        let local = |p: P3| [p[0], (p[1] - origin[1]) * cg + (p[2] - origin[2]) * sg];
        let set = &node_sets[si];
        let pts: Vec<[f64; 2]> = set.iter().map(|&i| local(nodes[i].pos)).collect();
        let ids: Vec<u32> = set.iter().map(|&i| nodes[i].id).collect();
        let boxes = &mesh.boxes[range.clone()];
        let mut targets: Vec<[f64; 2]> = boxes.iter().map(|b| local(b.load_point)).collect();
        targets.extend(boxes.iter().map(|b| local(b.collocation)));
        let (gv, gx) = plate_spline(&pts, &ids, &targets, &field)?;
        let nbs = boxes.len();
        for (bi, b) in boxes.iter().enumerate() {
            let row = range.start + bi;
            for (k, &node) in set.iter().enumerate() {
                for c in 0..3 {
                    let nc = b.normal[c];
                    if nc == 0.0 {
                        continue;
                    }
                    load[(row, 3 * node + c)] += gv[(bi, k)] * nc;
                    colloc[(row, 3 * node + c)] += gv[(nbs + bi, k)] * nc;
                    slope[(row, 3 * node + c)] += gx[(nbs + bi, k)] * nc;
                }
            }
        }
    }
    Ok(SplineMatrices { load, colloc, slope })
}

impl SplineMatrices {
    /// Nodal forces (3 per node) from box normal forces: the transpose of the load-point spline.
    pub fn forces_to_nodes(&self, box_forces: &DVector<f64>) -> DVector<f64> {
        self.load.transpose() * box_forces
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> (Vec<[f64; 2]>, Vec<u32>) {
        let mut p = Vec::new();
        for i in 0..5 {
            for j in 0..4 {
                p.push([i as f64 * 0.3, j as f64 * 0.5 + 0.05 * i as f64]);
            }
        }
        let ids = (1..=p.len() as u32).collect();
        (p, ids)
    }

    #[test]
    fn reproduces_linear_fields_and_interpolates_nodes() {
        let (p, ids) = grid();
        let targets = vec![[0.1, 0.2], [0.77, 1.1], p[7]];
        let (g, gx) = plate_spline(&p, &ids, &targets, "t").unwrap();
        let w: Vec<f64> = p.iter().map(|q| 0.3 + 2.0 * q[0] - 0.7 * q[1]).collect();
        let w = DVector::from_vec(w);
        let v = &g * &w;
        let d = &gx * &w;
        for (t, q) in targets.iter().enumerate() {
            assert!((v[t] - (0.3 + 2.0 * q[0] - 0.7 * q[1])).abs() < 1e-9);
            assert!((d[t] - 2.0).abs() < 1e-9);
        }
        // at a node the spline returns the node value of any field
        let w2 = DVector::from_fn(p.len(), |i, _| (i as f64 * 0.37).sin());
        assert!(((&g * &w2)[2] - w2[7]).abs() < 1e-9);
        // slope by finite differences of the spline itself
        let h = 1e-6;
        let (ga, _) = plate_spline(&p, &ids, &[[0.77 + h, 1.1], [0.77 - h, 1.1]], "t").unwrap();
        let fd = ((&ga * &w2)[0] - (&ga * &w2)[1]) / (2.0 * h);
        assert!((fd - (&gx * &w2)[1]).abs() < 1e-5, "{fd} vs {}", (&gx * &w2)[1]);
    }

    #[test]
    fn coincident_nodes_are_named() {
        let (mut p, ids) = grid();
        p[5] = p[2];
        let e = plate_spline(&p, &ids, &[[0.0, 0.0]], "aero.surfaces[1].spline_nodes")
            .unwrap_err()
            .to_string();
        assert!(e.contains("nodes 3 and 6") && e.contains("coincident"), "{e}");
    }

    #[test]
    fn collinear_nodes_are_an_error() {
        let p: Vec<[f64; 2]> = (0..5).map(|i| [i as f64, 0.0]).collect();
        let ids: Vec<u32> = (1..=5).collect();
        assert!(plate_spline(&p, &ids, &[[0.5, 0.5]], "t").is_err());
    }
}
