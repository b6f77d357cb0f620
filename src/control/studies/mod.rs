//! Closed-loop studies of the force controller on the sampled rig (Sect. 4.3): the rig is
//! discretised exactly (ZOH) at the controller's step, the controller runs its fused discrete
//! realisation, and the measured force may carry seeded Gaussian noise (Fig. 10's feedback noise).

pub mod sensitivity;
pub mod tracking;

use super::discretise::DiscreteController;
use super::realisation::ControllerRuntime;
use super::ss::StateSpace;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// The ZOH rig at the loop step, forces out (no feedthrough), fused [A_d | B_d] update.
pub struct SampledPlant {
    n: usize,
    m: usize,
    ab: Vec<f64>,
    c: Vec<f64>,
    p: usize,
    x: Vec<f64>,
    z: Vec<f64>,
}

impl SampledPlant {
    pub fn new(g: &StateSpace, step_s: f64) -> Result<Self, String> {
        if g.d.iter().any(|v| *v != 0.0) {
            return Err("the force plant must have no feedthrough".into());
        }
        let d = crate::rig::discrete::zoh(&g.a, &g.b, &g.c, step_s).map_err(|e| e.to_string())?;
        let (n, m, p) = (g.n_states(), g.n_inputs(), g.n_outputs());
        let mut ab = vec![0.0; n * (n + m)];
        for i in 0..n {
            for j in 0..n {
                ab[i * (n + m) + j] = d.ad[(i, j)];
            }
            for j in 0..m {
                ab[i * (n + m) + n + j] = d.bd[(i, j)];
            }
        }
        let mut c = vec![0.0; p * n];
        for i in 0..p {
            for j in 0..n {
                c[i * n + j] = g.c[(i, j)];
            }
        }
        Ok(SampledPlant {
            n,
            m,
            ab,
            c,
            p,
            x: vec![0.0; n],
            z: vec![0.0; n + m],
        })
    }

    pub fn output(&self, f: &mut [f64]) {
        for (i, fi) in f.iter_mut().enumerate().take(self.p) {
            *fi = self.c[i * self.n..(i + 1) * self.n]
                .iter()
                .zip(&self.x)
                .map(|(a, b)| a * b)
                .sum();
        }
    }

    pub fn step(&mut self, u: &[f64]) {
        let n = self.n;
        self.z[..n].copy_from_slice(&self.x);
        self.z[n..].copy_from_slice(u);
        for (row, xi) in self.ab.chunks_exact(n + self.m).zip(self.x.iter_mut()) {
            *xi = row.iter().zip(&self.z).map(|(a, b)| a * b).sum();
        }
    }
}

/// What one closed-loop run records at every step.
pub struct Run {
    pub step_s: f64,
    /// Forces on the structure (true, without noise), [step][channel].
    pub force: Vec<Vec<f64>>,
    /// References, [step][channel].
    pub reference: Vec<Vec<f64>>,
    /// Voltages, [step][channel].
    pub voltage: Vec<Vec<f64>>,
}

/// Run the loop for `n_steps` with reference `r(k, &mut [f64])` and feedback noise of standard
/// deviation `noise_sd_n` (N) on every measured force, seeded.
pub fn run_loop(
    g: &StateSpace,
    k: &DiscreteController,
    n_steps: usize,
    mut r: impl FnMut(usize, &mut [f64]),
    noise_sd_n: f64,
    seed: u64,
) -> Result<Run, String> {
    let mut plant = SampledPlant::new(g, k.step_s)?;
    let mut ctl = ControllerRuntime::new(k);
    let p = g.n_outputs();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, noise_sd_n.max(0.0)).map_err(|e| e.to_string())?;
    let (mut f, mut rv, mut e, mut u) = (vec![0.0; p], vec![0.0; p], vec![0.0; p], vec![0.0; p]);
    let mut run = Run {
        step_s: k.step_s,
        force: Vec::with_capacity(n_steps),
        reference: Vec::with_capacity(n_steps),
        voltage: Vec::with_capacity(n_steps),
    };
    for step in 0..n_steps {
        plant.output(&mut f);
        r(step, &mut rv);
        for i in 0..p {
            let noise = if noise_sd_n > 0.0 { normal.sample(&mut rng) } else { 0.0 };
            e[i] = rv[i] - (f[i] + noise);
        }
        ctl.step(&e, &mut u);
        plant.step(&u);
        if u.iter().any(|v| !v.is_finite()) {
            return Err(format!("the loop diverged at t = {} s", step as f64 * k.step_s));
        }
        run.force.push(f.clone());
        run.reference.push(rv.clone());
        run.voltage.push(u.clone());
    }
    Ok(run)
}
