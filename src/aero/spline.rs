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

/// Interpolation from nodal DOFs (6 per node: tx, ty, tz, rx, ry, rz) to box normal displacements.
/// The plate spline fills only the translation columns; the beam spline uses the rotations too.
#[derive(Debug, Clone)]
pub struct SplineMatrices {
    /// Normal displacement at each box's load point (n_box × 6 n_node).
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
    let mut load = DMatrix::zeros(nb, 6 * nn);
    let mut colloc = DMatrix::zeros(nb, 6 * nn);
    let mut slope = DMatrix::zeros(nb, 6 * nn);
    for (si, range) in mesh.surface_boxes.iter().enumerate() {
        let surf = &mesh.surfaces[si];
        let set = &node_sets[si];
        if let Some(spec) = &surf.beam_spline {
            // node_sets[si] holds the beam line, in the order given
            let pts: Vec<P3> = set.iter().map(|&i| nodes[i].pos).collect();
            let ids: Vec<u32> = set.iter().map(|&i| nodes[i].id).collect();
            let boxes = &mesh.boxes[range.clone()];
            let mut targets: Vec<P3> = boxes.iter().map(|b| b.load_point).collect();
            targets.extend(boxes.iter().map(|b| b.collocation));
            let normal = boxes.first().map_or([0.0, 0.0, 1.0], |b| b.normal);
            let field = format!("surfaces[{}].beam_spline", si + 1);
            let (gv, gx) = beam::beam_spline(&pts, &ids, spec.axis_direction, normal, &targets, &field)?;
            let nbs = boxes.len();
            for bi in 0..nbs {
                let row = range.start + bi;
                for (k, &node) in set.iter().enumerate() {
                    for c in 0..6 {
                        load[(row, 6 * node + c)] += gv[(bi, 6 * k + c)];
                        colloc[(row, 6 * node + c)] += gv[(nbs + bi, 6 * k + c)];
                        slope[(row, 6 * node + c)] += gx[(nbs + bi, 6 * k + c)];
                    }
                }
            }
            continue;
        }
        let field = format!("surfaces[{}].spline_nodes", si + 1);
        let g = surf.dihedral_deg.to_radians();
        let (cg, sg) = (g.cos(), g.sin());
        let origin = surf.root_le_m;
        let local = |p: P3| [p[0], (p[1] - origin[1]) * cg + (p[2] - origin[2]) * sg];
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
                    load[(row, 6 * node + c)] += gv[(bi, k)] * nc;
                    colloc[(row, 6 * node + c)] += gv[(nbs + bi, k)] * nc;
                    slope[(row, 6 * node + c)] += gx[(nbs + bi, k)] * nc;
                }
            }
        }
    }
    Ok(SplineMatrices { load, colloc, slope })
}

impl SplineMatrices {
    /// G Φ for load points, collocation points and slopes, with Φ over 6 DOFs per node. When no
    /// column of a rotation is used (plate splines only) the products run over the translations
    /// alone, so plate-spline models keep their old round-off to the last bit.
    pub fn times_modes(&self, phi: &DMatrix<f64>) -> [DMatrix<f64>; 3] {
        let mats = [&self.load, &self.colloc, &self.slope];
        let rotations = mats
            .iter()
            .any(|m| (0..m.ncols()).any(|c| c % 6 >= 3 && m.column(c).iter().any(|v| *v != 0.0)));
        if rotations {
            return mats.map(|m| m * phi);
        }
        let cols: Vec<usize> = (0..self.load.ncols()).filter(|c| c % 6 < 3).collect();
        let p3 = phi.select_rows(cols.iter());
        mats.map(|m| m.select_columns(cols.iter()) * &p3)
    }

    /// Nodal forces and moments (6 per node) from box normal forces: the transpose of the load-point spline.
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

pub mod beam {
    //! Beam spline (as NASTRAN's SPLINE2): a line of structural nodes along an elastic axis carries
    //! bending and torsion (translations and rotations) onto the boxes, so a stick model needs no
    //! rigid arms.
    //!
    //! Axis through the first node along ê (the given direction, in the surface plane), surface normal
    //! n̂, t̂ = n̂ × ê (in the plane, across the axis). A point P sits at s = (P − P₀)·ê along the axis
    //! and d = (P − P₀)·t̂ off it. With w_i = u_i·n̂, θe_i = θ_i·ê and θt_i = θ_i·t̂ at the nodes:
    //!   w(P) = w_a(s) + θe(s) d,   w_a Hermite-cubic between nodes with w_a' = −θt (the beam element's
    //!   own shape), θe linear between nodes; beyond the end nodes the end section moves rigidly.
    //! A rigid motion u = a + θ × (P − C) is reproduced exactly (w_a linear, θe constant), and so is
    //! Euler-Bernoulli bending that is cubic between nodes (the FE beam under nodal loads) and
    //! torsion linear between nodes.

    use super::super::error::{invalid, AeroError};
    use nalgebra::{DMatrix, Vector3};

    /// Normal displacement and its ∂/∂x (streamwise) at each target, over 6 DOFs per node
    /// (tx, ty, tz, rx, ry, rz): two n_target × 6 n_node matrices.
    pub fn beam_spline(
        nodes: &[[f64; 3]],
        ids: &[u32],
        direction: [f64; 3],
        normal: [f64; 3],
        targets: &[[f64; 3]],
        field: &str,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), AeroError> {
        let n = nodes.len();
        if n < 2 {
            return Err(invalid(
                format!("{field}.nodes"),
                format!("{n} nodes"),
                "the beam spline needs at least 2 nodes",
            ));
        }
        let nv = Vector3::from(normal);
        let dv = Vector3::from(direction);
        if !(nv.norm() > 0.0 && dv.norm() > 0.0) || nv.iter().chain(dv.iter()).any(|v| !v.is_finite()) {
            return Err(invalid(
                format!("{field}.axis_direction"),
                format!("{direction:?}"),
                "the axis direction and the surface normal must be finite and nonzero",
            ));
        }
        let nh = nv.normalize();
        let in_plane = dv - nh * dv.dot(&nh);
        if in_plane.norm() <= 1e-6 * dv.norm() {
            return Err(invalid(
                format!("{field}.axis_direction"),
                format!("{direction:?}"),
                "the elastic axis is normal to the surface: give a direction in its plane",
            ));
        }
        let e = in_plane.normalize();
        let t = nh.cross(&e);
        let p0 = Vector3::from(nodes[0]);
        let s: Vec<f64> = nodes.iter().map(|p| (Vector3::from(*p) - p0).dot(&e)).collect();
        let length = s[n - 1] - s[0];
        for i in 1..n {
            // NaN positions fail too
            if s[i] - s[i - 1] <= 1e-9 * length.abs().max(1e-300) || s[i].is_nan() {
                return Err(invalid(
                    format!("{field}.nodes"),
                    format!("nodes {} and {}", ids[i - 1], ids[i]),
                    "beam-spline nodes must advance along the axis direction, in order",
                ));
            }
        }
        let x = Vector3::x();
        let (ex, tx) = (e.dot(&x), t.dot(&x));
        let mut g = DMatrix::zeros(targets.len(), 6 * n);
        let mut gx = DMatrix::zeros(targets.len(), 6 * n);
        // per node: w = u·n̂ over (tx, ty, tz), θe = θ·ê and θt = θ·t̂ over (rx, ry, rz)
        let add = |m: &mut DMatrix<f64>, row: usize, node: usize, cw: f64, ce: f64, ct: f64| {
            for c in 0..3 {
                m[(row, 6 * node + c)] += cw * nh[c];
                m[(row, 6 * node + 3 + c)] += ce * e[c] + ct * t[c];
            }
        };
        for (r, p) in targets.iter().enumerate() {
            let q = Vector3::from(*p) - p0;
            let (sp, d) = (q.dot(&e), q.dot(&t));
            if sp <= s[0] || sp >= s[n - 1] {
                // beyond an end: that end's section moves rigidly
                let k = if sp <= s[0] { 0 } else { n - 1 };
                let ds = sp - s[k];
                // w = w_k − θt_k ds + θe_k d;  ∂w/∂x = −θt_k ê·x + θe_k t̂·x
                add(&mut g, r, k, 1.0, d, -ds);
                add(&mut gx, r, k, 0.0, tx, -ex);
                continue;
            }
            let i = s.partition_point(|v| *v <= sp).clamp(1, n - 1) - 1;
            let h = s[i + 1] - s[i];
            let u = (sp - s[i]) / h;
            // Hermite basis on [0, 1] and d/ds
            let (h00, h10, h01, h11) = (
                2.0 * u.powi(3) - 3.0 * u * u + 1.0,
                u.powi(3) - 2.0 * u * u + u,
                -2.0 * u.powi(3) + 3.0 * u * u,
                u.powi(3) - u * u,
            );
            let (d00, d10, d01, d11) = (
                (6.0 * u * u - 6.0 * u) / h,
                3.0 * u * u - 4.0 * u + 1.0,
                (-6.0 * u * u + 6.0 * u) / h,
                3.0 * u * u - 2.0 * u,
            );
            // w_a = h00 w_i + h10 h w'_i + h01 w_j + h11 h w'_j with w' = −θt; θe = (1−u) θe_i + u θe_j
            add(&mut g, r, i, h00, (1.0 - u) * d, -h10 * h);
            add(&mut g, r, i + 1, h01, u * d, -h11 * h);
            // ∂w/∂x = (w_a' + θe' d) ê·x + θe t̂·x
            add(&mut gx, r, i, d00 * ex, -d / h * ex + (1.0 - u) * tx, -d10 * ex);
            add(&mut gx, r, i + 1, d01 * ex, d / h * ex + u * tx, -d11 * ex);
        }
        Ok((g, gx))
    }

    #[cfg(test)]
    mod tests {
        use super::*;
        use nalgebra::DVector;

        /// A swept elastic axis in the z = 0 plane, nodes unevenly spaced, and boxes on both sides.
        type Setup = (Vec<[f64; 3]>, Vec<u32>, [f64; 3], Vec<[f64; 3]>);

        fn setup() -> Setup {
            let e = Vector3::new(0.3, 1.0, 0.0).normalize();
            let s = [0.0, 0.7, 1.1, 2.0, 3.2];
            let nodes: Vec<[f64; 3]> = s
                .iter()
                .map(|&v| (Vector3::new(0.5, 0.0, 0.0) + e * v).into())
                .collect();
            let ids = (1..=5).collect();
            let mut targets = Vec::new();
            for i in 0..12 {
                for j in 0..4 {
                    // inside and beyond both ends (y from −0.2 to 3.4), ahead of and behind the axis
                    targets.push([0.1 + 0.35 * j as f64 + 0.1 * i as f64, -0.2 + 0.3 * i as f64, 0.0]);
                }
            }
            (nodes, ids, e.into(), targets)
        }

        /// The 6 n nodal DOFs of a field u(P), θ(P).
        fn dofs(nodes: &[[f64; 3]], f: &dyn Fn(Vector3<f64>) -> (Vector3<f64>, Vector3<f64>)) -> DVector<f64> {
            let mut v = DVector::zeros(6 * nodes.len());
            for (k, p) in nodes.iter().enumerate() {
                let (u, th) = f(Vector3::from(*p));
                for c in 0..3 {
                    v[6 * k + c] = u[c];
                    v[6 * k + 3 + c] = th[c];
                }
            }
            v
        }

        #[test]
        fn rigid_plunge_and_pitch_about_any_axis_are_exact() {
            let (nodes, ids, e, targets) = setup();
            let (g, gx) = beam_spline(&nodes, &ids, e, [0.0, 0.0, 1.0], &targets, "t").unwrap();
            // plunge with some in-plane drift (which a normal displacement does not see)
            let a = Vector3::new(0.4, -0.2, 0.03);
            let w = &g * dofs(&nodes, &|_| (a, Vector3::zeros()));
            assert!(w.iter().all(|v| (v - 0.03).abs() < 1e-14), "{w}");
            // rotation θ about an arbitrary point C: u = θ × (P − C)
            let th = Vector3::new(0.013, -0.021, 0.007);
            let c = Vector3::new(-0.3, 0.8, 0.2);
            let q = dofs(&nodes, &|p| (th.cross(&(p - c)), th));
            let (w, wx) = (&g * &q, &gx * &q);
            for (r, p) in targets.iter().enumerate() {
                let exact = th.cross(&(Vector3::from(*p) - c)).z;
                // ∂/∂x of (θ × (P − C))·ẑ = (θ × x̂)·ẑ = −θ_y
                let exact_x = -th.y;
                assert!((w[r] - exact).abs() < 1e-14, "target {r}: {} vs {exact}", w[r]);
                assert!((wx[r] - exact_x).abs() < 1e-13, "target {r}: {} vs {exact_x}", wx[r]);
            }
        }

        #[test]
        fn cubic_bending_and_linear_torsion_are_exact_at_the_boxes() {
            let (nodes, ids, e, targets) = setup();
            let (g, gx) = beam_spline(&nodes, &ids, e, [0.0, 0.0, 1.0], &targets, "t").unwrap();
            let ev = Vector3::from(e);
            let tv = Vector3::z().cross(&ev);
            let p0 = Vector3::from(nodes[0]);
            let len = (Vector3::from(nodes[4]) - p0).dot(&ev);
            // cantilever under a tip load: w = s² (3L − s)/6 (times P/EI), slope w' = s (2L − s)/2;
            // a tip torque: θe = 0.01 s (uniform GJ)
            let w_a = |s: f64| s * s * (3.0 * len - s) / 6.0 * 1e-3;
            let dw = |s: f64| s * (2.0 * len - s) / 2.0 * 1e-3;
            let q = dofs(&nodes, &|p| {
                let s = (p - p0).dot(&ev);
                // rotation vector: about ê the twist, about t̂ minus the slope (w' = −θt)
                (Vector3::z() * w_a(s), ev * (0.01 * s) - tv * dw(s))
            });
            let (w, wx) = (&g * &q, &gx * &q);
            for (r, p) in targets.iter().enumerate() {
                let rel = Vector3::from(*p) - p0;
                let (s, d) = (rel.dot(&ev), rel.dot(&tv));
                if s < 0.0 || s > len {
                    continue; // beyond the ends the section moves rigidly (checked above)
                }
                let exact = w_a(s) + 0.01 * s * d;
                // ∂/∂x = (w_a' + θe' d) ê·x + θe t̂·x
                let exact_x = (dw(s) + 0.01 * d) * ev.x + 0.01 * s * tv.x;
                assert!((w[r] - exact).abs() < 1e-15, "target {r}: {} vs {exact}", w[r]);
                assert!((wx[r] - exact_x).abs() < 1e-14, "target {r}: {} vs {exact_x}", wx[r]);
            }
        }

        #[test]
        fn bad_axes_are_named() {
            let (nodes, ids, e, targets) = setup();
            let err = |n: &[[f64; 3]], d: [f64; 3]| {
                beam_spline(n, &ids, d, [0.0, 0.0, 1.0], &targets, "aero.surfaces[1].beam_spline")
                    .unwrap_err()
                    .to_string()
            };
            let m = err(&nodes, [0.0, 0.0, 2.0]);
            assert!(
                m.starts_with("aero.surfaces[1].beam_spline.axis_direction = [0.0, 0.0, 2.0]"),
                "{m}"
            );
            let mut back = nodes.clone();
            back.swap(1, 2);
            let m = err(&back, e);
            assert!(
                m.contains("nodes 2 and 3") && m.contains("advance along the axis"),
                "{m}"
            );
            let m = err(&nodes[..1], e);
            assert!(m.contains("at least 2 nodes"), "{m}");
        }
    }
}
