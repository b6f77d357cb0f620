#![allow(clippy::field_reassign_with_default)] // each test changes one parameter of the defaults
//! State-space assembly checked against closed forms.

use super::continuous::{OutputKind, RigStateSpace};
use super::design::{ExciterPlacement, RigDesign};
use super::{discrete, frf, simulator_for};
use crate::exciters::ExciterParams;
use crate::structure::modal_model::{Component, ModalModel, Mode, Node, MODAL_MODEL_FORMAT};
use nalgebra::{Complex, DMatrix};

/// One node, one mode: a single-DOF structure of modal mass `mass_kg` and frequency `f_hz`
/// whose shape at the node is `phi`.
fn single_mode(f_hz: f64, mass_kg: f64, zeta: f64, phi: f64) -> ModalModel {
    ModalModel {
        format: MODAL_MODEL_FORMAT.into(),
        name: "sdof".into(),
        description: String::new(),
        nodes: vec![Node {
            id: 7,
            x_m: 0.0,
            y_m: 0.0,
            z_m: 0.0,
        }],
        components: vec![Component::Tz],
        modes: vec![Mode {
            frequency_hz: f_hz,
            damping_ratio: zeta,
            modal_mass_kg: mass_kg,
            shape: vec![vec![phi]],
        }],
    }
}

fn design(modal: ModalModel, params: ExciterParams) -> RigDesign {
    RigDesign {
        name: "t".into(),
        modal,
        exciters: vec![ExciterPlacement {
            node_id: 7,
            component: Component::Tz,
            params,
            shape: None,
        }],
        internal_step_s: 1e-4,
    }
}

#[test]
fn exciter_alone_resonates_at_sqrt_k_over_m() {
    // A massless, stiffless structure and a negligible force constant leave the bare
    // suspension: poles at −c/2m ± i√(k/m − (c/2m)²).
    let mut p = ExciterParams::default();
    p.force_constant_n_a = 1e-9;
    let ss = RigStateSpace::from_design(&design(single_mode(0.0, 1e-12, 0.0, 1.0), p)).unwrap();
    let mech = ss.poles().unwrap().into_iter().find(|z| z.im > 1.0).unwrap();
    let wn = (p.stiffness_n_m / p.mass_kg).sqrt();
    assert!(
        (mech.norm() - wn).abs() / wn < 1e-6,
        "|s| = {} vs √(k/m) = {}",
        mech.norm(),
        wn
    );
    let zeta = -mech.re / mech.norm();
    let zeta_ref = p.damping_n_s_m / (2.0 * (p.stiffness_n_m * p.mass_kg).sqrt());
    assert!((zeta - zeta_ref).abs() < 1e-6);
}

#[test]
fn electromechanical_poles_solve_the_coupled_cubic() {
    // Exciter on a free point: (m s² + c s + k)(L s + R) + K_f² s = 0.
    let p = ExciterParams::default();
    let ss = RigStateSpace::from_design(&design(single_mode(0.0, 1e-12, 0.0, 1.0), p)).unwrap();
    let (m, c, k, kf, r, l) = (
        p.mass_kg,
        p.damping_n_s_m,
        p.stiffness_n_m,
        p.force_constant_n_a,
        p.resistance_ohm,
        p.inductance_h,
    );
    let cubic = |s: Complex<f64>| (s * s * m + s * c + k) * (s * l + r) + s * kf * kf;
    let eig = ss.a.clone().complex_eigenvalues();
    let mut roots = 0;
    for s in eig.iter() {
        // The structure's own (massless) modal DOF gives poles of its own; count the cubic's.
        let scale = (s.norm().powi(3) * m * l).max(1.0);
        if cubic(*s).norm() / scale < 1e-8 {
            roots += 1;
        }
    }
    assert!(roots >= 3, "found {roots} roots of the cubic among {:?}", eig);
}

#[test]
fn dc_current_is_gv_v_over_r_and_force_splits_with_stiffness() {
    // At DC İ = 0 and ẋ' = 0, so I = G_V V / R whatever the structure; the static force on the
    // structure is K_f I K_s / (K_s + k) with K_s the structure's point stiffness ω² m̄ / φ².
    let p = ExciterParams::default();
    let (f_hz, mbar, phi) = (12.0, 40.0, 0.8);
    let ss = RigStateSpace::from_design(&design(single_mode(f_hz, mbar, 0.02, phi), p)).unwrap();
    let h = frf::continuous_frf(&ss.a, &ss.b, &ss.c, 0.0).unwrap();
    let i_dc = h[(ss.output_row(OutputKind::CoilCurrent, 0), 0)];
    assert!((i_dc.re - p.amplifier_gain / p.resistance_ohm).abs() < 1e-12 && i_dc.im.abs() < 1e-12);
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let ks = w * w * mbar / (phi * phi);
    let f_ref = p.blocked_dc_force_per_volt() * ks / (ks + p.stiffness_n_m);
    let f_dc = h[(ss.output_row(OutputKind::ExciterForce, 0), 0)];
    assert!((f_dc.re - f_ref).abs() / f_ref < 1e-12, "{} vs {}", f_dc.re, f_ref);
    // A blocked rod (very stiff structure) gives the blocked-coil force K_f G_V / R.
    let stiff = RigStateSpace::from_design(&design(single_mode(5e3, 1e4, 0.02, 1.0), p)).unwrap();
    let h = frf::continuous_frf(&stiff.a, &stiff.b, &stiff.c, 0.0).unwrap();
    let f_blocked = h[(stiff.output_row(OutputKind::ExciterForce, 0), 0)].re;
    assert!((f_blocked - p.blocked_dc_force_per_volt()).abs() / p.blocked_dc_force_per_volt() < 1e-6);
}

#[test]
fn force_output_obeys_the_rod_equation_in_time() {
    // f = K_f I − m a − c v − k d with a, v, d the point motion (eq 16 with f' = −f).
    let p = ExciterParams::default();
    let d = design(single_mode(9.0, 25.0, 0.02, 1.3), p);
    let (ss, mut sim) = simulator_for(&d).unwrap();
    sim.set_input(0, 0.7);
    for step in 0..500 {
        sim.advance(1 + step % 3);
        let y = sim.outputs().clone();
        let g = |k| y[ss.output_row(k, 0)];
        let f = p.force_constant_n_a * g(OutputKind::CoilCurrent)
            - p.mass_kg * g(OutputKind::PointAcceleration)
            - p.damping_n_s_m * g(OutputKind::PointVelocity)
            - p.stiffness_n_m * g(OutputKind::PointDisplacement);
        assert!((f - g(OutputKind::ExciterForce)).abs() < 1e-9 * (1.0 + f.abs()));
    }
}

#[test]
fn sampled_frf_tends_to_continuous_as_the_step_shrinks() {
    let p = ExciterParams::default();
    let d = design(single_mode(9.0, 25.0, 0.02, 1.3), p);
    let ss = RigStateSpace::from_design(&d).unwrap();
    let hc = frf::continuous_frf(&ss.a, &ss.b, &ss.c, 20.0).unwrap();
    let row = ss.output_row(OutputKind::ExciterForce, 0);
    let mut last = f64::INFINITY;
    for step in [1e-3, 1e-4, 1e-5] {
        let dz = discrete::zoh(&ss.a, &ss.b, &ss.c, step).unwrap();
        let hd = frf::discrete_frf(&dz.ad, &dz.bd, &dz.c, step, 20.0).unwrap();
        // ZOH adds a half-step delay: H_d ≈ H e^{−iωh/2}.
        let corr = Complex::from_polar(1.0, -std::f64::consts::PI * 20.0 * step);
        let err = ((hd[(row, 0)] - hc[(row, 0)] * corr) / hc[(row, 0)]).norm();
        assert!(err < last, "error must fall with the step: {err} after {last}");
        last = err;
    }
    assert!(last < 1e-4);
}

/// The worst relative error ‖E − R‖_max / ‖R‖_max over the blocks of [A_d B_d] between the state
/// groups q̇ (n), q (n), I (j) and the inputs (j): each block holds one physical kind of
/// coefficient, so a normwise error over the whole matrix would hide the small ones.
fn exp_error(e: &DMatrix<f64>, r: &DMatrix<f64>, n_modes: usize, j: usize) -> f64 {
    let groups = [(0, n_modes), (n_modes, n_modes), (2 * n_modes, j), (2 * n_modes + j, j)];
    let mut worst = 0.0_f64;
    for &(r0, nr) in &groups[..3] {
        for &(c0, nc) in &groups {
            let rb = r.view((r0, c0), (nr, nc));
            if rb.amax() > 0.0 {
                worst = worst.max((e.view((r0, c0), (nr, nc)) - rb).amax() / rb.amax());
            }
        }
    }
    worst
}

#[test]
fn step_matrices_match_a_double_double_exponential() {
    // the FMU's step matrices for the built-in rigs against an exponential in ~32 digits
    for name in ["paper-plate", "experimental-plate"] {
        let lc = crate::case::load(name, &[]).unwrap();
        let design = crate::pipeline::rig_design(&lc).unwrap();
        let ss = RigStateSpace::from_design(&design).unwrap();
        let h = design.internal_step_s;
        let aug = super::discrete::augmented(&ss.a, &ss.b, h);
        let reference = super::expm_reference::exp_double_double(&aug);
        let plain = exp_error(&aug.clone().exp(), &reference, ss.n_modes, ss.n_exciters);
        let zoh = super::discrete::zoh(&ss.a, &ss.b, &ss.c, h).unwrap();
        let (n, m) = (ss.a.nrows(), ss.b.ncols());
        let mut ours = DMatrix::zeros(n + m, n + m);
        ours.view_mut((0, 0), (n, n)).copy_from(&zoh.ad);
        ours.view_mut((0, n), (n, m)).copy_from(&zoh.bd);
        let after = exp_error(&ours, &reference, ss.n_modes, ss.n_exciters);
        println!("{name}: {n} states, h = {h} s: worst block error nalgebra exp {plain:.3e}, balanced {after:.3e}");
        assert!(after < 1e-13, "{name}: {after:e}");
    }
}

#[test]
fn poles_and_step_matrices_of_a_nan_state_matrix_are_errors() {
    let mut ss =
        RigStateSpace::from_design(&design(single_mode(10.0, 0.5, 0.02, 1.0), ExciterParams::default())).unwrap();
    ss.a[(1, 0)] = f64::NAN;
    let e = ss.poles().unwrap_err().to_string();
    assert!(e.contains("rig state matrix A") && e.contains("NaN"), "{e}");
    assert_eq!(
        discrete::zoh(&ss.a, &ss.b, &ss.c, 1e-4).unwrap_err(),
        discrete::DiscretiseError::NotFinite { step_s: 1e-4 }
    );
}
