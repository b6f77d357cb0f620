//! Size limits: what a run would allocate, estimated from the case before anything is
//! allocated, against a memory limit; and caps on work that makes no sense for time.
//!
//! The limit is `DWT_MEMORY_LIMIT_MB` when set, else half of the machine's memory (MemTotal in
//! /proc/meminfo), else 4 GiB. The estimates are lower bounds of the big arrays of each stage,
//! so a run that passes may still use more, but one that fails would surely not fit.

/// Environment variable that sets the memory limit in MiB.
pub const ENV_VAR: &str = "DWT_MEMORY_LIMIT_MB";

/// Fallback when the machine's memory cannot be read.
const FALLBACK_BYTES: f64 = 4.0 * GIB;

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// Internal rig steps of one demo run above which it takes tens of minutes (about 3 µs a step
/// on the paper plate's 24 states, more on bigger rigs, plus the DFTs of the record).
pub const MAX_INTERNAL_STEPS: f64 = 1e8;

/// Points of one flutter sweep (velocities or k values): 500 times the defaults, far finer than
/// any V-g plot; beyond it a run takes minutes to hours.
pub const MAX_SWEEP_POINTS: usize = 100_000;

/// The limit in bytes and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryLimit {
    pub bytes: f64,
    pub source: String,
}

impl MemoryLimit {
    /// `DWT_MEMORY_LIMIT_MB`, else half of MemTotal, else 4 GiB.
    pub fn from_env() -> MemoryLimit {
        let env = std::env::var(ENV_VAR).ok();
        let meminfo = std::fs::read_to_string("/proc/meminfo").ok();
        Self::from_sources(env.as_deref(), meminfo.as_deref())
    }

    /// The rule of `from_env` on given texts (an unparsable variable is ignored, not fatal).
    pub fn from_sources(env_mb: Option<&str>, meminfo: Option<&str>) -> MemoryLimit {
        if let Some(mb) = env_mb.and_then(|s| s.trim().parse::<f64>().ok()) {
            if mb.is_finite() && mb > 0.0 {
                return MemoryLimit {
                    bytes: mb * 1024.0 * 1024.0,
                    source: ENV_VAR.to_string(),
                };
            }
        }
        if let Some(kb) = meminfo.and_then(mem_total_kib) {
            return MemoryLimit {
                bytes: 0.5 * kb * 1024.0,
                source: format!("half of the machine's memory; set {ENV_VAR} to change it"),
            };
        }
        MemoryLimit {
            bytes: FALLBACK_BYTES,
            source: format!("default; set {ENV_VAR} to change it"),
        }
    }
}

/// MemTotal in KiB from /proc/meminfo text.
fn mem_total_kib(text: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// What a stage would allocate: `bytes` and a short account of where it comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// "the sweep would store"
    pub what: String,
    pub bytes: f64,
    /// "3.2e8 samples x 5 signals x 8 B"
    pub detail: String,
}

impl Estimate {
    /// `Err(reason)` when over the limit: "the sweep would store 8.0e11 bytes (...), over the
    /// 11.8 GiB limit (DWT_MEMORY_LIMIT_MB)".
    pub fn check(&self, limit: &MemoryLimit) -> Result<(), String> {
        if self.bytes.is_finite() && self.bytes <= limit.bytes {
            return Ok(());
        }
        // below 0.1 GiB in MiB, so a small limit does not read "0.0 GiB"
        let size = if limit.bytes < 0.1 * GIB {
            format!("{:.1} MiB", limit.bytes / (1024.0 * 1024.0))
        } else {
            format!("{:.1} GiB", limit.bytes / GIB)
        };
        Err(format!(
            "{} {:.1e} bytes ({}), over the {size} limit ({})",
            self.what, self.bytes, self.detail, limit.source
        ))
    }
}

/// The demo sweep's record: one voltage and one force per exciter per communication step.
pub fn sweep_record(n_samples: f64, n_exciters: usize) -> Estimate {
    let signals = (1 + n_exciters) as f64;
    Estimate {
        what: "the sweep would store".into(),
        bytes: n_samples * signals * 8.0,
        detail: format!("{n_samples:.1e} samples x {signals} signals x 8 B"),
    }
}

/// Bytes kept per point of a flutter sweep, per branch: the V-g point (64 B), the tracked root
/// with its eigenvector, and the JSON value the report becomes (about 100 B per field).
const FLUTTER_BYTES_PER_POINT: f64 = 1000.0;

/// A flutter solution's branches: `points` sweep points (velocities or k values, summed over
/// methods and Mach numbers) times `n_branches` roots.
pub fn flutter_points(points: f64, n_branches: usize) -> Estimate {
    Estimate {
        what: "the flutter sweeps would keep".into(),
        bytes: points * n_branches as f64 * FLUTTER_BYTES_PER_POINT,
        detail: format!("{points:.1e} sweep points x {n_branches} branches x ~{FLUTTER_BYTES_PER_POINT} B"),
    }
}

/// A shell or beam model: the element K and M kept for assembly (24 x 24 doubles each for a
/// quad) and the assembled K and M, whose pattern couples each node to its ~9 neighbours (six
/// DOFs each): 324 non-zeros per node, a value and a row index each, for both matrices. The
/// factor's fill-in comes on top. The Lanczos basis keeps at least two vectors per mode.
pub fn fe_model(n_nodes: f64, n_elements: f64, n_modes: usize) -> Estimate {
    let element = n_elements * 2.0 * 24.0 * 24.0 * 8.0;
    let nnz = 324.0 * n_nodes;
    let assembled = 2.0 * nnz * 16.0;
    let basis = lanczos_basis_bytes(n_nodes, n_modes);
    Estimate {
        what: "the FE model would need at least".into(),
        bytes: element + assembled + basis,
        detail: format!(
            "{n_nodes:.1e} nodes, {:.1e} DOFs, {n_elements:.1e} elements; K and M with ~{nnz:.1e} non-zeros each, \
             {basis:.1e} B of Lanczos vectors for {n_modes} modes, before the factor's fill-in",
            6.0 * n_nodes
        ),
    }
}

/// Two DOF-long vectors per wanted mode.
pub fn lanczos_basis_bytes(n_nodes: f64, n_modes: usize) -> f64 {
    6.0 * n_nodes * 2.0 * n_modes as f64 * 8.0
}

#[cfg(test)]
mod tests {
    use super::*;

    const MEMINFO: &str = "MemTotal:       24683536 kB\nMemFree:         1000 kB\n";

    #[test]
    fn limit_is_the_variable_else_half_of_memtotal_else_4_gib() {
        let l = MemoryLimit::from_sources(Some("512"), Some(MEMINFO));
        assert_eq!(l.bytes, 512.0 * 1048576.0);
        assert_eq!(l.source, ENV_VAR);
        let l = MemoryLimit::from_sources(None, Some(MEMINFO));
        assert_eq!(l.bytes, 24683536.0 * 512.0);
        let l = MemoryLimit::from_sources(Some("lots"), None);
        assert_eq!(l.bytes, 4.0 * GIB);
        let l = MemoryLimit::from_sources(Some("-3"), Some("nothing here"));
        assert_eq!(l.bytes, 4.0 * GIB);
    }

    #[test]
    fn sweep_estimate_is_samples_times_signals_times_eight() {
        // 1e7 s at 1e-4 s: 1e11 samples of voltage + 4 forces.
        let e = sweep_record(1e11, 4);
        assert_eq!(e.bytes, 1e11 * 5.0 * 8.0);
        let limit = MemoryLimit {
            bytes: GIB,
            source: ENV_VAR.into(),
        };
        let msg = e.check(&limit).unwrap_err();
        assert!(
            msg.contains("4.0e12 bytes") && msg.contains("1.0 GiB") && msg.contains(ENV_VAR),
            "{msg}"
        );
        assert!(sweep_record(1.6e5, 4).check(&limit).is_ok());
    }

    #[test]
    fn fe_estimate_counts_elements_and_pattern() {
        // 10 x 10 quads: 121 nodes, 100 elements.
        let e = fe_model(121.0, 100.0, 10);
        assert_eq!(
            e.bytes,
            100.0 * 9216.0 + 2.0 * 324.0 * 121.0 * 16.0 + 726.0 * 20.0 * 8.0
        );
    }
}
