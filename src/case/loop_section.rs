//! The `[loop]` section of a case: the defaults of `dwt loop` and the spillover-aware placement search
//! (every key can also be given on the command line, which wins).

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlacementChoice {
    /// Kammer's effective independence over the aero model's modes (paper Sect. 3).
    #[default]
    Efi,
    /// Exchanges from the EfI set minimising the DWT flutter-speed error under shape noise.
    Spillover,
}

/// Where the loop's candidate points are (`[loop] candidates`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CandidateChoice {
    /// tz of the structure's free nodes.
    Structure,
    /// The aero boxes' centres, their shapes through the aero spline (the skin a rig touches).
    Surface,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopSection {
    /// Number of points j (sensors = exciters) when `nodes` is not given.
    #[serde(default = "d_points")]
    pub points: usize,
    /// Points by hand (node ids); overrides `points` and `placement`.
    #[serde(default)]
    pub nodes: Option<Vec<u32>>,
    #[serde(default)]
    pub placement: PlacementChoice,
    /// Candidate points: the structure's nodes or the lifting surface (default: "surface" when an aero
    /// surface hangs on a beam spline, i.e. a stick model, else "structure").
    #[serde(default)]
    pub candidates: Option<CandidateChoice>,
    /// Modes m of the loop's aerodynamic model (default min(j, aero.n_modes)).
    #[serde(default)]
    pub modes: Option<usize>,
    /// Which truth modes (1-based) the aero model carries, instead of the first m (e.g. the two that flutter).
    #[serde(default)]
    pub aero_mode_list: Option<Vec<usize>>,
    /// Relative mode-shape error ε in percent.
    #[serde(default)]
    pub noise_percent: f64,
    /// Pure delay between measurement and applied force (ms).
    #[serde(default)]
    pub delay_ms: f64,
    /// Seed of the noise draw.
    #[serde(default = "d_seed")]
    pub seed: u64,
    /// Shape error (percent) the spillover-aware search scores sets under.
    #[serde(default = "d_search_noise")]
    pub search_noise_percent: f64,
    /// Seeded draws per score in the search.
    #[serde(default = "d_search_seeds")]
    pub search_seeds: usize,
    /// Largest cond(Φ̂_j) the search admits.
    #[serde(default = "d_max_condition")]
    pub max_condition: f64,
    /// Lag states of the loop's minimum-state aero model (fitted over the loop's whole k range, so it needs
    /// more than the reference RFA of [aero.rfa]).
    #[serde(default = "d_aero_lags")]
    pub aero_lags: usize,
    /// The two speeds (m/s) of the time method's free-decay plot (default ±2 % of the detected speed).
    #[serde(default)]
    pub decay_speeds_m_s: Option<[f64; 2]>,
}

fn d_points() -> usize {
    4
}
fn d_seed() -> u64 {
    1
}
fn d_search_noise() -> f64 {
    10.0
}
fn d_search_seeds() -> usize {
    24
}
fn d_max_condition() -> f64 {
    10.0
}
fn d_aero_lags() -> usize {
    6
}

impl Default for LoopSection {
    fn default() -> Self {
        LoopSection {
            points: d_points(),
            nodes: None,
            placement: PlacementChoice::default(),
            candidates: None,
            modes: None,
            aero_mode_list: None,
            noise_percent: 0.0,
            delay_ms: 0.0,
            seed: d_seed(),
            search_noise_percent: d_search_noise(),
            search_seeds: d_search_seeds(),
            max_condition: d_max_condition(),
            aero_lags: d_aero_lags(),
            decay_speeds_m_s: None,
        }
    }
}

impl LoopSection {
    /// The loop's nodes and point count after the command-line flags: `--nodes` wins, then the case's
    /// nodes unless `--points`/`--placement` ask for placed points (`placed_by_flag`), then the point count.
    pub fn nodes_and_points(
        &self,
        nodes_flag: Option<Vec<u32>>,
        points_flag: Option<usize>,
        placed_by_flag: bool,
    ) -> (Option<Vec<u32>>, usize) {
        let nodes = nodes_flag.or_else(|| self.nodes.clone().filter(|_| !placed_by_flag));
        let j = nodes.as_ref().map_or(points_flag.unwrap_or(self.points), |n| n.len());
        (nodes, j)
    }

    /// How many aero modes the loop of `j` points carries: the case's mode list or count, else j (at most
    /// the case's `available`).
    pub fn aero_mode_count(&self, j: usize, available: usize) -> usize {
        self.aero_mode_list
            .as_ref()
            .map(|l| l.len())
            .or(self.modes)
            .unwrap_or(j.min(available))
    }

    /// The first rule a value breaks, as (key, value, reason).
    pub fn check(&self) -> Result<(), (&'static str, String, &'static str)> {
        if self.points == 0 {
            return Err(("loop.points", self.points.to_string(), "must be >= 1"));
        }
        if let Some(n) = &self.nodes {
            if n.is_empty() {
                return Err(("loop.nodes", "[]".into(), "name at least one node, or remove the key"));
            }
        }
        if self.modes == Some(0) {
            return Err(("loop.modes", "0".into(), "must be >= 1"));
        }
        if let Some(l) = &self.aero_mode_list {
            if l.is_empty() || l.contains(&0) || l.iter().enumerate().any(|(k, i)| l[..k].contains(i)) {
                return Err((
                    "loop.aero_mode_list",
                    format!("{l:?}"),
                    "name distinct modes, numbered from 1",
                ));
            }
        }
        for (key, v) in [
            ("loop.noise_percent", self.noise_percent),
            ("loop.search_noise_percent", self.search_noise_percent),
        ] {
            if !(v.is_finite() && (0.0..100.0).contains(&v)) {
                return Err((key, v.to_string(), "must be in [0, 100)"));
            }
        }
        if !(self.delay_ms.is_finite() && self.delay_ms >= 0.0) {
            return Err(("loop.delay_ms", self.delay_ms.to_string(), "must be finite and >= 0"));
        }
        if self.search_seeds == 0 || self.search_seeds > 10_000 {
            return Err((
                "loop.search_seeds",
                self.search_seeds.to_string(),
                "must be in 1..=10000",
            ));
        }
        if !(self.max_condition.is_finite() && self.max_condition >= 1.0) {
            return Err((
                "loop.max_condition",
                self.max_condition.to_string(),
                "must be finite and >= 1 (a condition number is at least 1)",
            ));
        }
        if let Some(d) = self.decay_speeds_m_s {
            if d.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(("loop.decay_speeds_m_s", format!("{d:?}"), "two speeds, finite and > 0"));
            }
        }
        if self.aero_lags == 0 || self.aero_lags > 20 {
            return Err(("loop.aero_lags", self.aero_lags.to_string(), "must be in 1..=20"));
        }
        Ok(())
    }
}
