//! The Hodges & Pierce typical section (Introduction to Structural Dynamics and Aeroelasticity,
//! 2nd ed., §5.5; docs/references.md) with Theodorsen aerodynamics flutters at U_F/(b ω_θ) = 2.184,
//! ω_F/ω_θ = 0.649: a = −1/5, e = −1/10 (x_θ = e − a = 0.1), μ = 20, r² = 6/25, ω_h/ω_θ = 0.4.
//! All three methods must give it within 0.5 %.

use dwt::aero::gaf::{ComplexMatrix, GafSet, GAF_FORMAT};
use dwt::aero::rfa::{fit_gaf_set, RfaSettings};
use dwt::aero::theodorsen::section_q;
use dwt::flutter::{solve, DensitySpec, FlutterInput, FlutterSettings, Method, StructuralMatrices};
use std::f64::consts::PI;

const B_M: f64 = 1.0;
const RHO: f64 = 1.225;
const OMEGA_THETA: f64 = 50.0;

fn section() -> (StructuralMatrices, GafSet) {
    let (a, x_th, mu, r2, sigma) = (-0.2, 0.1, 20.0, 0.24, 0.4);
    let m = mu * PI * RHO * B_M * B_M; // kg per metre of span
    let mb2 = m * B_M * B_M;
    // coordinates (h/b up, α nose up), CG x_θ b aft of the elastic axis
    let structure = StructuralMatrices {
        mass: vec![vec![mb2, -x_th * mb2], vec![-x_th * mb2, r2 * mb2]],
        damping: vec![vec![0.0; 2]; 2],
        stiffness: vec![
            vec![mb2 * (sigma * OMEGA_THETA).powi(2), 0.0],
            vec![0.0, mb2 * r2 * OMEGA_THETA * OMEGA_THETA],
        ],
    };
    let k: Vec<f64> = (0..=60).map(|i| 0.025 * i as f64).collect();
    let q = vec![k
        .iter()
        .map(|&k| {
            let s = section_q(k, a, B_M);
            ComplexMatrix::from_matrix(&nalgebra::DMatrix::from_fn(2, 2, |i, j| s[(i, j)]))
        })
        .collect()];
    let gaf = GafSet {
        format: GAF_FORMAT.into(),
        method: "strip-theodorsen".into(),
        b_ref_m: B_M,
        mach: vec![0.0],
        k,
        n_modes: 2,
        mode_frequencies_hz: vec![],
        n_boxes: 0,
        q,
    };
    (structure, gaf)
}

fn settings(methods: Vec<Method>) -> FlutterSettings {
    FlutterSettings {
        density: DensitySpec::Fixed(RHO),
        velocities_m_s: (0..200).map(|i| 40.0 + 160.0 * i as f64 / 199.0).collect(),
        mach: vec![0.0],
        methods,
        k_points: 300,
        delay_s: 0.0,
    }
}

#[test]
fn all_three_methods_give_hodges_pierce() {
    let (structure, gaf) = section();
    let rfa = fit_gaf_set(&gaf, &RfaSettings::default()).unwrap();
    let set = settings(vec![Method::Pk, Method::K, Method::StateSpace]);
    let report = solve(
        &FlutterInput {
            structure: &structure,
            gaf: &gaf,
            rfa: Some(&rfa),
            settings: &set,
        },
        &|_, _, _| {},
    )
    .unwrap();
    for r in &report.results {
        let f = r
            .flutter
            .as_ref()
            .unwrap_or_else(|| panic!("{}: no flutter; {:?}", r.method.name(), r.warnings));
        let u = f.velocity_m_s / (B_M * OMEGA_THETA);
        let w = 2.0 * PI * f.frequency_hz / OMEGA_THETA;
        println!(
            "{:>11}: U_F/(b ω_θ) = {u:.4} ({:+.3} %), ω_F/ω_θ = {w:.4} ({:+.3} %), k {:.4}, {:.1} ms, warnings {:?}",
            r.method.name(),
            100.0 * (u / 2.184 - 1.0),
            100.0 * (w / 0.649 - 1.0),
            f.reduced_frequency,
            1e3 * r.solve_time_s,
            r.warnings
        );
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
        assert!(
            (u / 2.184 - 1.0).abs() < 0.005,
            "{}: U_F/(b ω_θ) = {u}",
            r.method.name()
        );
        assert!((w / 0.649 - 1.0).abs() < 0.005, "{}: ω_F/ω_θ = {w}", r.method.name());
        // the flutter mode is a pitch-plunge coalescence: both in-vacuo modes take part
        assert!(f.participation.iter().all(|p| *p > 0.05), "{:?}", f.participation);
        assert!(r
            .divergence
            .as_ref()
            .is_some_and(|d| d.velocity_m_s.unwrap() > f.velocity_m_s));
    }
}

/// Divergence of the typical section: q_D = k_θ / (2π b² · (½ + a) · 2) per unit span, i.e.
/// K_αα = q_D Q_αα(0) with Q_αα(0) = 2π b² · 2 (a + ½) (Theodorsen's steady moment about the axis).
#[test]
fn static_divergence_is_the_closed_form() {
    let (structure, gaf) = section();
    let set = settings(vec![Method::Pk]);
    let report = solve(
        &FlutterInput {
            structure: &structure,
            gaf: &gaf,
            rfa: None,
            settings: &set,
        },
        &|_, _, _| {},
    )
    .unwrap();
    let d = report.results[0].divergence.as_ref().unwrap();
    let k_alpha = structure.stiffness[1][1];
    let qd = k_alpha / (2.0 * PI * B_M * B_M * 2.0 * (-0.2 + 0.5));
    println!(
        "divergence q {:.2} Pa (closed form {qd:.2}), V {:?}",
        d.dynamic_pressure_pa, d.velocity_m_s
    );
    assert!((d.dynamic_pressure_pa / qd - 1.0).abs() < 1e-9);
}
