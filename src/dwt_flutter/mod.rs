//! The DWT's flutter speed in the frequency domain (docs/physics.md): with ideal actuation the loop replaces
//! the truth's Q(ik) by Q_dwt(ik) = P Q_mm(ik) T e^{−iωτ} (see `equivalence`), which the flutter stage's p-k
//! solves (no RFA, no time stepping). For studies that solve thousands of loops, `point` continues the
//! reference flutter point to the loop's one directly; `truth` holds what the loop is measured against,
//! `loops` solves one loop, `study` the paper's tables and figures.

pub mod actuation;
pub mod delay_budget;
pub mod loops;
pub mod mc_stats;
pub mod path_pk;
pub mod point;
pub mod study;
pub mod truth;

pub use loops::{LoopFlutter, LoopSpec};
pub use point::{FlutterPoint, NeutralPointSolver};
pub use truth::Truth;
