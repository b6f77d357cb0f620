//! Sparse assembly of K and M over the free DOFs.
//!
//! Element matrices are built once (global axes, 6 DOFs per node), their diagonals decide the
//! empty DOFs, and the CSC pattern comes from node adjacency: column (node n, component c) holds
//! every free DOF of every node that shares an element with n, so rows are sorted by
//! construction and each element entry is scattered by a binary search in its column.
//! K and M share one pattern.

use nalgebra::{DMatrix, Vector3};

use super::constraints::{constrained_flags, DofMap};
use super::elements::{beam, mass, mitc3, mitc4, shell::ShellSection, spring};
use super::error::FeError;
use super::mesh::{component_dof, FeModel};
use super::sparse::CscMatrix;

/// One element's contribution: the node positions it joins and its matrices over their DOFs.
struct Contribution {
    nodes: Vec<usize>,
    k: Option<DMatrix<f64>>,
    m: Option<DMatrix<f64>>,
}

/// K and M over the free DOFs, with the map back to nodes and components.
#[derive(Debug, Clone)]
pub struct Assembled {
    pub dof_map: DofMap,
    pub k: CscMatrix,
    pub m: CscMatrix,
    /// rᵀ M r for a unit rigid translation r along x, y, z over all DOFs (before constraints):
    /// the total mass the assembled M carries.
    pub total_mass_kg: [f64; 3],
}

/// Assemble the model. `auto_constrain` removes DOFs with neither stiffness nor mass.
pub fn assemble(model: &FeModel, auto_constrain: bool) -> Result<Assembled, FeError> {
    let idx = model.validate()?;
    let pos = |id: u32| idx.get(id).expect("validated node id");
    let xyz = |p: usize| Vector3::from(model.nodes[p].xyz_m);
    let mut parts: Vec<Contribution> = Vec::with_capacity(model.shells.len() + model.beams.len());
    for s in &model.shells {
        let key = if s.key.is_empty() {
            format!("shell {}", s.id)
        } else {
            s.key.clone()
        };
        let nodes: Vec<usize> = s.nodes.iter().map(|&n| pos(n)).collect();
        let sec = match &s.layup {
            None => ShellSection::new(&model.materials[s.material], s.thickness_m),
            Some(l) => ShellSection::laminate(
                &model.laminates[l.laminate],
                s.thickness_m,
                l.axis_direction,
                l.angle_deg,
            ),
        };
        let em = if nodes.len() == 4 {
            mitc4::matrices(
                &[xyz(nodes[0]), xyz(nodes[1]), xyz(nodes[2]), xyz(nodes[3])],
                &sec,
                &key,
            )?
        } else {
            mitc3::matrices(&[xyz(nodes[0]), xyz(nodes[1]), xyz(nodes[2])], &sec, &key)?
        };
        parts.push(Contribution {
            nodes,
            k: Some(em.k),
            m: Some(em.m),
        });
    }
    for b in &model.beams {
        let key = if b.key.is_empty() {
            format!("beam {}", b.id)
        } else {
            b.key.clone()
        };
        let nodes = vec![pos(b.nodes[0]), pos(b.nodes[1])];
        let em = beam::matrices(
            [xyz(nodes[0]), xyz(nodes[1])],
            [Vector3::from(b.offsets_m[0]), Vector3::from(b.offsets_m[1])],
            Vector3::from(b.orientation),
            &b.section,
            &key,
        )?;
        parts.push(Contribution {
            nodes,
            k: Some(em.k),
            m: Some(em.m),
        });
    }
    for pm in &model.masses {
        parts.push(Contribution {
            nodes: vec![pos(pm.node)],
            k: None,
            m: Some(mass::matrix(pm.mass_kg, Vector3::from(pm.offset_m), pm.inertia_kg_m2)),
        });
    }
    // Springs enter as scalar entries over full DOF numbers.
    let mut spring_entries = Vec::new();
    let mut spring_pairs = Vec::new();
    for s in &model.springs {
        let a = 6 * pos(s.node) + component_dof(s.component);
        let b = s.other.map(|(n, c)| 6 * pos(n) + component_dof(c));
        if let Some((n, _)) = s.other {
            spring_pairs.push((pos(s.node), pos(n)));
        }
        spring_entries.extend(spring::entries(a, b, s.stiffness));
    }

    // Diagonals over the full DOFs → empty DOFs.
    let n_full = model.n_dofs();
    let mut kd = vec![0.0; n_full];
    let mut md = vec![0.0; n_full];
    for c in &parts {
        for (la, &na) in c.nodes.iter().enumerate() {
            for d in 0..6 {
                let l = 6 * la + d;
                if let Some(k) = &c.k {
                    kd[6 * na + d] += k[(l, l)].abs();
                }
                if let Some(m) = &c.m {
                    md[6 * na + d] += m[(l, l)].abs();
                }
            }
        }
    }
    for &(r, c, v) in &spring_entries {
        if r == c {
            kd[r] += v.abs();
        }
    }
    // "Empty" relative to the largest diagonal of the same kind (translation or rotation).
    let kind_max = |v: &[f64], rot: bool| {
        v.iter()
            .enumerate()
            .filter(|(k, _)| (k % 6 >= 3) == rot)
            .map(|(_, x)| *x)
            .fold(0.0, f64::max)
    };
    let (kt, kr, mt, mr) = (
        kind_max(&kd, false),
        kind_max(&kd, true),
        kind_max(&md, false),
        kind_max(&md, true),
    );
    let empty: Vec<bool> = (0..n_full)
        .map(|k| {
            let rot = k % 6 >= 3;
            let (ks, ms) = if rot { (kr, mr) } else { (kt, mt) };
            kd[k] <= 1e-13 * ks && md[k] <= 1e-13 * ms
        })
        .collect();
    let dof_map = DofMap::new(&constrained_flags(model, &idx), &empty, auto_constrain);

    // Node adjacency (sorted, with self).
    let n_nodes = model.nodes.len();
    let mut adj: Vec<Vec<usize>> = (0..n_nodes).map(|i| vec![i]).collect();
    for c in &parts {
        for &a in &c.nodes {
            adj[a].extend(c.nodes.iter().copied());
        }
    }
    for &(a, b) in &spring_pairs {
        adj[a].push(b);
        adj[b].push(a);
    }
    for a in adj.iter_mut() {
        a.sort_unstable();
        a.dedup();
    }
    // Pattern: equations are node-major, so rows come out sorted.
    let n = dof_map.n_free();
    let mut col_ptr = Vec::with_capacity(n + 1);
    col_ptr.push(0);
    let mut row_idx = Vec::new();
    for &(node, _) in &dof_map.dofs {
        for &m in &adj[node] {
            for d in 0..6 {
                if let Some(e) = dof_map.equation[6 * m + d] {
                    row_idx.push(e);
                }
            }
        }
        col_ptr.push(row_idx.len());
    }
    let nnz = row_idx.len();
    let mut k = CscMatrix {
        n,
        col_ptr,
        row_idx,
        values: vec![0.0; nnz],
    };
    let mut m = CscMatrix {
        values: vec![0.0; nnz],
        ..k.clone()
    };
    for c in &parts {
        let eqs: Vec<Option<usize>> = c
            .nodes
            .iter()
            .flat_map(|&p| (0..6).map(move |d| 6 * p + d))
            .map(|k| dof_map.equation[k])
            .collect();
        for (lj, ej) in eqs.iter().enumerate() {
            let Some(ej) = *ej else { continue };
            for (li, ei) in eqs.iter().enumerate() {
                let Some(ei) = *ei else { continue };
                let p = k.position(ei, ej).expect("adjacency covers every element entry");
                if let Some(ke) = &c.k {
                    k.values[p] += ke[(li, lj)];
                }
                if let Some(me) = &c.m {
                    m.values[p] += me[(li, lj)];
                }
            }
        }
    }
    for &(r, c, v) in &spring_entries {
        if let (Some(er), Some(ec)) = (dof_map.equation[r], dof_map.equation[c]) {
            let p = k.position(er, ec).expect("springs are in the adjacency");
            k.values[p] += v;
        }
    }
    let mut total_mass_kg = [0.0; 3];
    for c in &parts {
        if let Some(me) = &c.m {
            for (d, t) in total_mass_kg.iter_mut().enumerate() {
                let idx: Vec<usize> = (0..c.nodes.len()).map(|a| 6 * a + d).collect();
                *t += idx
                    .iter()
                    .flat_map(|&i| idx.iter().map(move |&j| (i, j)))
                    .map(|(i, j)| me[(i, j)])
                    .sum::<f64>();
            }
        }
    }
    Ok(Assembled {
        dof_map,
        k,
        m,
        total_mass_kg,
    })
}
