//! DwtLoop's running `growth_rate` output (src/fmi/loop_fmu/monitor.rs) against the loop's eigenvalues.
//! The FMU is driven through the C ABI as an importer drives it; the reference is the real part of the
//! least-stable root of the loop as sampled (src/closed_loop/sampled.rs: ln λ(Φ)/h of the one-step
//! transition matrix, read by stepping unit states), at a speed below and one above the family's onset.
//! The monitor only sees the point displacements, so this checks its estimator (window, log-RMS slope),
//! not the loop's physics: that the number a master reads is the root's growth rate once the faster modes
//! have decayed. With the former 0.1 s window (shorter than one period of the paper plate's first mode)
//! it read +0.79 1/s on a decaying response.

use crate::family;

use dwt::closed_loop::sampled;
use dwt::fmi::loop_fmu::DAMPING_WINDOW_PERIODS;
use dwt::fmi::resources::FmuPayload;
use family::AbiFmu;

/// Run time (s) after which the least-stable root dominates the point motions.
const RUN_S: f64 = 20.0;
/// Communication step (s): ten loop steps.
const COMM_S: f64 = 1e-3;

#[test]
fn growth_rate_output_is_the_least_stable_roots_real_part_below_and_above_the_onset() {
    let lc = dwt::case::load("paper-plate", &[]).unwrap();
    let f = dwt::pipeline::fmu_family::fmu_family(&lc).unwrap();
    let FmuPayload::DwtLoop(design) = &f.looped.fmu else {
        panic!("the family's loop FMU is not a DwtLoop");
    };
    let v_f = f
        .info
        .controlled_loop_flutter_speed_m_s
        .expect("the paper plate's loop flutters");
    // the default window spans several periods of the slowest truth mode
    let mp = &f.modal_points;
    let f_low = (0..mp.n_modes)
        .map(|r| (mp.stiffness[r][r] / mp.mass[r][r]).sqrt() / (2.0 * std::f64::consts::PI))
        .fold(f64::INFINITY, f64::min);
    assert!(
        design.damping_window_s * f_low >= DAMPING_WINDOW_PERIODS - 1e-9,
        "window {} s against a {f_low} Hz slowest mode",
        design.damping_window_s
    );
    for factor in [0.93, 1.04] {
        let v = factor * v_f;
        let mut tl = design.design.time_loop().unwrap();
        let root = sampled::abscissa(&mut tl, v).unwrap();
        let fmu = AbiFmu::with_start(&f.looped, "DwtLoop", &[("flow_velocity", v)]);
        let g_vr = fmu.vr("growth_rate");
        let n = (RUN_S / COMM_S).round() as u64;
        for k in 0..n {
            assert_eq!(fmu.step(k as f64 * COMM_S, COMM_S), 0, "doStep {k} at {v} m/s");
        }
        let mut g = [0.0];
        assert_eq!(fmu.get(&[g_vr], &mut g), 0);
        let want = root.growth_rate_1_s;
        eprintln!(
            "{v:.2} m/s ({factor} x onset {v_f:.2}): FMU growth_rate {:+.4} 1/s, sampled root {want:+.4} 1/s at {:.3} Hz",
            g[0], root.frequency_hz
        );
        assert_eq!(want > 0.0, factor > 1.0, "root {want} 1/s at {factor} x onset");
        assert!(
            (g[0] - want).abs() <= 0.1 * want.abs() + 0.02,
            "{v} m/s: growth_rate {} against the root's {want} 1/s",
            g[0]
        );
    }
}
