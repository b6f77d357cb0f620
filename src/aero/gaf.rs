//! Generalised aerodynamic forces (paper eq 20): Q(ik) = Φᵀ G_kᵀ S Δcp(ik), with Δcp the solution
//! of D(M, k) Δcp = −W(ik) G Φ by the LU factors of D, W = −(∂/∂x + i k/b) (conventions in
//! `aero/mod.rs`). f̄_aero = q∞ Q q; Q is per unit dynamic pressure (m² × shape units²).

use super::dlm::{Aic, DlmKernel};
use super::error::{invalid, AeroError};
use super::geometry::mesh::AeroMesh;
use super::spline::SplineMatrices;
use super::C64;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

pub const GAF_FORMAT: &str = "dwt-gaf/1";

/// A complex matrix as two row-major real arrays (plain JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComplexMatrix {
    pub re: Vec<Vec<f64>>,
    pub im: Vec<Vec<f64>>,
}

impl ComplexMatrix {
    pub fn from_matrix(m: &DMatrix<C64>) -> ComplexMatrix {
        ComplexMatrix {
            re: (0..m.nrows())
                .map(|i| (0..m.ncols()).map(|j| m[(i, j)].re).collect())
                .collect(),
            im: (0..m.nrows())
                .map(|i| (0..m.ncols()).map(|j| m[(i, j)].im).collect())
                .collect(),
        }
    }

    pub fn to_matrix(&self) -> DMatrix<C64> {
        let r = self.re.len();
        let c = self.re.first().map_or(0, |row| row.len());
        DMatrix::from_fn(r, c, |i, j| C64::new(self.re[i][j], self.im[i][j]))
    }
}

/// A real matrix as row-major arrays.
pub fn real_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

pub fn from_real_rows(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let r = rows.len();
    let c = rows.first().map_or(0, |row| row.len());
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

/// The GAFs of one model over a Mach list and a reduced-frequency list: what the RFA, the flutter
/// solver and the DWT loop consume.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GafSet {
    pub format: String,
    /// "dlm-quartic", "dlm-parabolic" or "strip-theodorsen".
    pub method: String,
    /// Reference semi-chord b of k = ω b / V (m).
    pub b_ref_m: f64,
    pub mach: Vec<f64>,
    pub k: Vec<f64>,
    pub n_modes: usize,
    /// Natural frequencies of the modes (Hz), for reference.
    pub mode_frequencies_hz: Vec<f64>,
    pub n_boxes: usize,
    /// q[m][i]: Q(i k_i) at mach[m], n_modes × n_modes.
    pub q: Vec<Vec<ComplexMatrix>>,
}

impl ComplexMatrix {
    /// Both parts `n × n`.
    pub fn is_square(&self, n: usize) -> bool {
        self.re.len() == n
            && self.im.len() == n
            && self
                .re
                .iter()
                .chain(&self.im)
                .all(|r| r.len() == n && r.iter().all(|v| v.is_finite()))
    }
}

impl GafSet {
    pub fn q_matrix(&self, mach_index: usize, k_index: usize) -> DMatrix<C64> {
        self.q[mach_index][k_index].to_matrix()
    }

    /// Check a set read from a file before use: format, lists, and every matrix n × n.
    pub fn validate(&self) -> Result<(), AeroError> {
        if self.format != GAF_FORMAT {
            return Err(invalid("format", &self.format, format!("expected \"{GAF_FORMAT}\"")));
        }
        check_lists(&self.mach, &self.k)?;
        if self.q.len() != self.mach.len() {
            return Err(invalid(
                "q",
                format!("{} Mach rows", self.q.len()),
                "needs one row per Mach number",
            ));
        }
        for (m, row) in self.q.iter().enumerate() {
            if row.len() != self.k.len() {
                return Err(invalid(
                    format!("q[{}]", m + 1),
                    format!("{} matrices", row.len()),
                    "needs one matrix per reduced frequency",
                ));
            }
            for (i, q) in row.iter().enumerate() {
                if !q.is_square(self.n_modes) {
                    return Err(invalid(
                        format!("q[{}][{}]", m + 1, i + 1),
                        "matrix",
                        format!("must be {0} x {0} and finite (n_modes)", self.n_modes),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Read and check a GAF set (`dwt-gaf/1` JSON).
    pub fn from_json_str(text: &str) -> Result<GafSet, AeroError> {
        let g: GafSet = serde_json::from_str(text).map_err(|e| invalid("gaf.json", "text", e.to_string()))?;
        g.validate()?;
        Ok(g)
    }
}

/// Check a Mach list and a k list.
pub fn check_lists(machs: &[f64], ks: &[f64]) -> Result<(), AeroError> {
    if machs.is_empty() {
        return Err(invalid("mach", "[]", "give at least one Mach number"));
    }
    for (i, &m) in machs.iter().enumerate() {
        if !(m.is_finite() && (0.0..1.0).contains(&m)) {
            return Err(invalid(
                format!("mach[{}]", i + 1),
                m,
                "must be in [0, 1): the doublet-lattice method is subsonic",
            ));
        }
    }
    if ks.is_empty() {
        return Err(invalid(
            "reduced_frequencies",
            "[]",
            "give at least one reduced frequency",
        ));
    }
    for (i, &k) in ks.iter().enumerate() {
        if !(k.is_finite() && k >= 0.0) {
            return Err(invalid(
                format!("reduced_frequencies[{}]", i + 1),
                k,
                "must be finite and >= 0 (k = ω b / V)",
            ));
        }
        if i > 0 && k <= ks[i - 1] {
            return Err(invalid(
                format!("reduced_frequencies[{}]", i + 1),
                k,
                format!("must increase (previous {})", ks[i - 1]),
            ));
        }
    }
    Ok(())
}

/// DLM generalised forces of one mesh and one set of mode shapes.
pub struct GafSolver {
    pub mesh: AeroMesh,
    pub kernel: DlmKernel,
    pub b_ref: f64,
    /// Box normal displacement at load points, collocation displacement and slope, per mode
    /// (n_box × n_modes): G Φ.
    pub load_modes: DMatrix<f64>,
    pub colloc_modes: DMatrix<f64>,
    pub slope_modes: DMatrix<f64>,
}

impl GafSolver {
    /// `phi` holds the nodal DOFs of each mode (6 n_node × n_modes, tx ty tz rx ry rz per node).
    pub fn new(
        mesh: AeroMesh,
        kernel: DlmKernel,
        b_ref: f64,
        spline: &SplineMatrices,
        phi: &DMatrix<f64>,
    ) -> Result<GafSolver, AeroError> {
        if !(b_ref.is_finite() && b_ref > 0.0) {
            return Err(invalid("reference_chord_m", 2.0 * b_ref, "must be finite and > 0"));
        }
        let [load_modes, colloc_modes, slope_modes] = spline.times_modes(phi);
        Ok(GafSolver {
            kernel,
            b_ref,
            load_modes,
            colloc_modes,
            slope_modes,
            mesh,
        })
    }

    pub fn n_modes(&self) -> usize {
        self.load_modes.ncols()
    }

    /// Normalwash of every mode at reduced frequency k: W = −(∂d/∂x + i (k/b) d).
    pub fn normalwash(&self, k: f64) -> DMatrix<C64> {
        let kb = k / self.b_ref;
        DMatrix::from_fn(self.slope_modes.nrows(), self.n_modes(), |i, j| {
            -C64::new(self.slope_modes[(i, j)], kb * self.colloc_modes[(i, j)])
        })
    }

    /// Q(ik) at one (M, k), and the box pressures of every mode.
    #[allow(non_snake_case)]
    pub fn q_at(&self, mach: f64, k: f64) -> Result<(DMatrix<C64>, DMatrix<C64>), AeroError> {
        let aic = Aic::new(&self.mesh, mach, k, self.b_ref, self.kernel)?;
        let cp = aic.pressures(&self.normalwash(k))?;
        // Q = (G_k Φ)ᵀ S Δcp, S = diag(box area)
        let mut f = cp.clone();
        for (i, b) in self.mesh.boxes.iter().enumerate() {
            for j in 0..f.ncols() {
                f[(i, j)] *= b.area_m2;
            }
        }
        let Q = self.load_modes.transpose().map(|v| C64::new(v, 0.0)) * f;
        Ok((Q, cp))
    }

    /// The GAF set over Mach and k lists.
    pub fn gaf_set(&self, machs: &[f64], ks: &[f64], mode_frequencies_hz: &[f64]) -> Result<GafSet, AeroError> {
        check_lists(machs, ks)?;
        let mut q = Vec::new();
        for &m in machs {
            let mut row = Vec::new();
            for &k in ks {
                row.push(ComplexMatrix::from_matrix(&self.q_at(m, k)?.0));
            }
            q.push(row);
        }
        Ok(GafSet {
            format: GAF_FORMAT.to_string(),
            method: match self.kernel {
                DlmKernel::Quartic => "dlm-quartic",
                DlmKernel::Parabolic => "dlm-parabolic",
            }
            .to_string(),
            b_ref_m: self.b_ref,
            mach: machs.to_vec(),
            k: ks.to_vec(),
            n_modes: self.n_modes(),
            mode_frequencies_hz: mode_frequencies_hz.to_vec(),
            n_boxes: self.mesh.n_boxes(),
            q,
        })
    }
}
