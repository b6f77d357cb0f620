//! The DWT's flutter speed in the frequency domain (DESIGN.md §2): with ideal actuation the loop replaces
//! the truth's Q(ik) by Q_dwt(ik) = P Q_mm(ik) T e^{−iωτ} (see `equivalence`), and the flutter stage's p-k
//! solves it (no RFA, no time stepping). For studies that solve thousands of loops, `point` continues the
//! reference flutter point to the loop's one directly.

pub mod point;

pub use point::{FlutterPoint, NeutralPointSolver};
