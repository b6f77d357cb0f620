//! The box mesh: every surface cut into trapezoidal boxes, each with its doublet line, collocation
//! point, load point, normal, chord and area (conventions in `aero/mod.rs`).

use super::surface::Surface;
use crate::aero::error::{invalid, AeroError};
use serde::{Deserialize, Serialize};

pub type P3 = [f64; 3];

/// How box edges are distributed along a chord or a span.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    #[default]
    Uniform,
    /// Edges at (1 − cos(π i/n))/2: boxes cluster at both ends.
    Cosine,
}

impl Spacing {
    /// Fractions 0 = t_0 < t_1 < ... < t_n = 1.
    pub fn fractions(self, n: usize) -> Vec<f64> {
        (0..=n)
            .map(|i| {
                let t = i as f64 / n as f64;
                match self {
                    Spacing::Uniform => t,
                    Spacing::Cosine => 0.5 * (1.0 - (std::f64::consts::PI * t).cos()),
                }
            })
            .collect()
    }
}

/// Flow symmetry about the plane y = 0 (the surfaces given are the starboard half).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Symmetry {
    /// The surfaces are the whole configuration.
    #[default]
    None,
    /// Half-span model: a mirror image with the same Δcp (symmetric motion, or a wall at y = 0).
    Symmetric,
    /// Half-span model, mirror image with opposite Δcp (antisymmetric motion).
    Antisymmetric,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AeroBox {
    /// Index of the surface in the mesh's list.
    pub surface: usize,
    /// Corners: 1 inboard LE, 2 inboard TE, 3 outboard TE, 4 outboard LE.
    pub corners: [P3; 4],
    /// Inboard and outboard ends of the doublet (bound vortex) line at 1/4 chord.
    pub doublet_in: P3,
    pub doublet_out: P3,
    /// Load point: 1/4 chord of the midspan chord.
    pub load_point: P3,
    /// Collocation (normalwash) point: 3/4 chord of the midspan chord.
    pub collocation: P3,
    /// Unit normal.
    pub normal: P3,
    /// Streamwise chord at midspan (m).
    pub chord_m: f64,
    pub area_m2: f64,
}

fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add_scaled(a: P3, s: f64, b: P3) -> P3 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}
fn cross(a: P3, b: P3) -> P3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: P3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

impl AeroBox {
    /// A box from its corners (1 inboard LE, 2 inboard TE, 3 outboard TE, 4 outboard LE).
    pub fn from_corners(surface: usize, c: [P3; 4]) -> AeroBox {
        let l1 = sub(c[1], c[0]); // inboard chord
        let l2 = sub(c[2], c[3]); // outboard chord
        let b1 = sub(c[3], c[0]); // leading edge, inboard → outboard
        let b2 = sub(c[2], c[1]); // trailing edge
        let lm = [(l1[0] + l2[0]) / 2.0, (l1[1] + l2[1]) / 2.0, (l1[2] + l2[2]) / 2.0];
        let bm = [(b1[0] + b2[0]) / 2.0, (b1[1] + b2[1]) / 2.0, (b1[2] + b2[2]) / 2.0];
        let nv = cross(lm, bm);
        let area = norm(nv);
        let normal = if area > 0.0 {
            [nv[0] / area, nv[1] / area, nv[2] / area]
        } else {
            [0.0, 0.0, 1.0]
        };
        let mid_le = add_scaled(c[0], 0.5, b1);
        AeroBox {
            surface,
            corners: c,
            doublet_in: add_scaled(c[0], 0.25, l1),
            doublet_out: add_scaled(c[3], 0.25, l2),
            load_point: add_scaled(mid_le, 0.25, lm),
            collocation: add_scaled(mid_le, 0.75, lm),
            normal,
            chord_m: lm[0],
            area_m2: area,
        }
    }

    /// Mirror image in the plane y = 0, re-ordered so it is again inboard→outboard left-to-right
    /// (its normal is the mirror of this one's: still up for a flat wing).
    pub fn mirrored(&self) -> AeroBox {
        let m = |p: P3| [p[0], -p[1], p[2]];
        let c = self.corners;
        // The old outboard edge becomes the new inboard (smaller-y) edge.
        AeroBox::from_corners(self.surface, [m(c[3]), m(c[2]), m(c[1]), m(c[0])])
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AeroMesh {
    pub surfaces: Vec<Surface>,
    pub boxes: Vec<AeroBox>,
    /// Range of box indices of each surface.
    pub surface_boxes: Vec<std::ops::Range<usize>>,
    pub symmetry: Symmetry,
}

impl AeroMesh {
    /// Cut every surface into boxes: spanwise strips from root to tip, chordwise from LE to TE
    /// within a strip (box index = strip · n_chord + row).
    pub fn new(surfaces: &[Surface], symmetry: Symmetry) -> Result<AeroMesh, AeroError> {
        if surfaces.is_empty() {
            return Err(invalid("surfaces", "[]", "at least one lifting surface is needed"));
        }
        let mut boxes = Vec::new();
        let mut ranges = Vec::new();
        for (si, s) in surfaces.iter().enumerate() {
            let field = format!("surfaces[{}]", si + 1);
            s.validate(&field)?;
            let (r, t) = s.le_points();
            let eta = s.span_spacing.fractions(s.n_span);
            let xi = s.chord_spacing.fractions(s.n_chord);
            let point = |e: f64, x: f64| -> P3 {
                let c = s.root_chord_m + e * (s.tip_chord_m - s.root_chord_m);
                [
                    r[0] + e * (t[0] - r[0]) + x * c,
                    r[1] + e * (t[1] - r[1]),
                    r[2] + e * (t[2] - r[2]),
                ]
            };
            let start = boxes.len();
            let scale = s.span_m.max(s.root_chord_m).max(s.tip_chord_m);
            for i in 0..s.n_span {
                for j in 0..s.n_chord {
                    let b = AeroBox::from_corners(
                        si,
                        [
                            point(eta[i], xi[j]),
                            point(eta[i], xi[j + 1]),
                            point(eta[i + 1], xi[j + 1]),
                            point(eta[i + 1], xi[j]),
                        ],
                    );
                    if b.area_m2.is_nan() || b.area_m2 <= 1e-12 * scale * scale || b.chord_m <= 0.0 {
                        return Err(invalid(
                            field.clone(),
                            format!("box {} (strip {}, row {})", boxes.len() - start + 1, i + 1, j + 1),
                            format!(
                                "box has zero area or chord (area {:.3e} m², chord {:.3e} m); check span_m, root_chord_m, tip_chord_m",
                                b.area_m2, b.chord_m
                            ),
                        ));
                    }
                    boxes.push(b);
                }
            }
            ranges.push(start..boxes.len());
        }
        if symmetry != Symmetry::None {
            for (i, b) in boxes.iter().enumerate() {
                for p in b.corners {
                    if p[1] < -1e-9 * (1.0 + p[1].abs()) {
                        return Err(invalid(
                            format!("surfaces[{}].root_le_m", b.surface + 1),
                            format!("box {} corner at y = {}", i + 1, p[1]),
                            "a half-span (symmetry) model must lie in y >= 0",
                        ));
                    }
                }
            }
        }
        Ok(AeroMesh {
            surfaces: surfaces.to_vec(),
            boxes,
            surface_boxes: ranges,
            symmetry,
        })
    }

    pub fn n_boxes(&self) -> usize {
        self.boxes.len()
    }

    /// Sum of box areas (of the surfaces given; the mirror half is not counted).
    pub fn area_m2(&self) -> f64 {
        self.boxes.iter().map(|b| b.area_m2).sum()
    }

    /// Mirror images of every box (for the symmetry image system).
    pub fn mirrored_boxes(&self) -> Vec<AeroBox> {
        self.boxes.iter().map(|b| b.mirrored()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_boxes_have_quarter_and_three_quarter_points() {
        let s = Surface::rectangle(1.0, 4.0, 10, 20);
        let m = AeroMesh::new(&[s], Symmetry::None).unwrap();
        assert_eq!(m.n_boxes(), 200);
        let b = &m.boxes[0];
        assert!((b.area_m2 - 0.02).abs() < 1e-14);
        assert!((b.load_point[0] - 0.025).abs() < 1e-14 && (b.collocation[0] - 0.075).abs() < 1e-14);
        assert!((b.collocation[1] - 0.1).abs() < 1e-14);
        assert_eq!(b.normal, [0.0, 0.0, 1.0]);
        assert!((m.area_m2() - 4.0).abs() < 1e-12);
    }

    #[test]
    fn mirror_keeps_left_to_right_and_up() {
        let mut s = Surface::rectangle(1.0, 2.0, 2, 2);
        s.dihedral_deg = 10.0;
        let m = AeroMesh::new(&[s], Symmetry::Symmetric).unwrap();
        let b = &m.boxes[3];
        let mb = b.mirrored();
        assert!(mb.doublet_in[1] < mb.doublet_out[1]);
        assert!((mb.normal[1] + b.normal[1]).abs() < 1e-14 && (mb.normal[2] - b.normal[2]).abs() < 1e-14);
        assert!(mb.normal[2] > 0.0 && (mb.area_m2 - b.area_m2).abs() < 1e-14);
    }

    #[test]
    fn zero_span_and_bad_counts_are_named() {
        let mut s = Surface::rectangle(1.0, 0.0, 4, 4);
        let e = AeroMesh::new(&[s.clone()], Symmetry::None).unwrap_err().to_string();
        assert!(e.contains("surfaces[1].span_m = 0"), "{e}");
        s.span_m = 1.0;
        s.n_chord = 0;
        let e = AeroMesh::new(&[s], Symmetry::None).unwrap_err().to_string();
        assert!(e.contains("surfaces[1].n_chord = 0"), "{e}");
    }

    #[test]
    fn cosine_spacing_clusters_at_ends() {
        let f = Spacing::Cosine.fractions(4);
        assert!((f[1] - 0.5 * (1.0 - (std::f64::consts::PI / 4.0).cos())).abs() < 1e-15);
        assert_eq!(f[0], 0.0);
        assert!((f[4] - 1.0).abs() < 1e-15);
    }
}
