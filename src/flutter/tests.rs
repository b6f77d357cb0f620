//! Failure paths of the flutter solvers: a NaN anywhere a solver reads, and an aero-augmented
//! mass matrix that the RFA makes singular, end in one typed error instead of a hang or a NaN
//! spectrum. The model is the Hodges & Pierce typical section of tests/it/flutter_typical_section.rs.

use super::crossings::divergence;
use super::error::FlutterError;
use super::gaf_spline::GafSpline;
use super::k_method::KMethod;
use super::pk::PkProblem;
use super::tracking::RootProblem;
use super::{solve, Atmosphere, DensitySpec, FlutterInput, FlutterSettings, Method, StructuralMatrices};
use crate::aero::gaf::{real_rows, ComplexMatrix, GafSet, GAF_FORMAT};
use crate::aero::rfa::{fit_gaf_set, RfaSet, RfaSettings};
use crate::aero::theodorsen::section_q;
use crate::aero::C64;
use nalgebra::DMatrix;
use std::f64::consts::PI;

const RHO: f64 = 1.225;

fn section() -> (StructuralMatrices, GafSet) {
    let (a, x_th, mu, r2, sigma, w_th): (f64, f64, f64, f64, f64, f64) = (-0.2, 0.1, 20.0, 0.24, 0.4, 50.0);
    let mb2 = mu * PI * RHO;
    let structure = StructuralMatrices {
        mass: vec![vec![mb2, -x_th * mb2], vec![-x_th * mb2, r2 * mb2]],
        damping: vec![vec![0.0; 2]; 2],
        stiffness: vec![
            vec![mb2 * (sigma * w_th).powi(2), 0.0],
            vec![0.0, mb2 * r2 * w_th * w_th],
        ],
    };
    let k: Vec<f64> = (0..=60).map(|i| 0.025 * i as f64).collect();
    let q = vec![k
        .iter()
        .map(|&k| {
            let s = section_q(k, a, 1.0);
            ComplexMatrix::from_matrix(&DMatrix::from_fn(2, 2, |i, j| s[(i, j)]))
        })
        .collect()];
    let gaf = GafSet {
        format: GAF_FORMAT.into(),
        method: "strip-theodorsen".into(),
        b_ref_m: 1.0,
        mach: vec![0.0],
        k,
        n_modes: 2,
        mode_frequencies_hz: vec![],
        n_boxes: 0,
        q,
    };
    (structure, gaf)
}

fn spline(gaf: &GafSet) -> GafSpline {
    let q: Vec<_> = (0..gaf.k.len()).map(|i| gaf.q_matrix(0, i)).collect();
    GafSpline::new(&gaf.k, &q).unwrap()
}

fn settings(method: Method) -> FlutterSettings {
    FlutterSettings {
        density: DensitySpec::Fixed(RHO),
        velocities_m_s: (0..50).map(|i| 40.0 + 3.0 * i as f64).collect(),
        mach: vec![0.0],
        methods: vec![method],
        k_points: 100,
        delay_s: 0.0,
    }
}

fn is_nan_error(e: &FlutterError) -> bool {
    e.to_string().contains("NaN")
}

#[test]
fn pk_candidates_of_a_nan_structure_are_an_error() {
    let (sm, gaf) = section();
    let mut st = sm.build().unwrap();
    st.k[(1, 0)] = f64::NAN;
    let sp = spline(&gaf);
    let p = PkProblem::new(&st, &sp, 1.0);
    let e = p.candidates(100.0, RHO, C64::new(0.0, 20.0)).unwrap_err();
    assert!(is_nan_error(&e) && e.to_string().contains("p-k at V = 100 m/s"), "{e}");
}

#[test]
fn k_method_on_a_nan_gaf_is_an_error() {
    let (sm, mut gaf) = section();
    gaf.q[0][30].re[0][1] = f64::NAN;
    let st = sm.build().unwrap();
    let sp = spline(&gaf);
    let km = KMethod::new(&st, &sp, 1.0, RHO).unwrap();
    let grid: Vec<f64> = (0..50).map(|i| 1.5 - 0.028 * i as f64).collect();
    let e = km.sweep(&grid).unwrap_err();
    assert!(is_nan_error(&e) && e.to_string().starts_with("k method at k = "), "{e}");
}

#[test]
fn divergence_of_a_nan_a0_is_an_error() {
    let (sm, _) = section();
    let st = sm.build().unwrap();
    let mut a0 = DMatrix::from_element(2, 2, 1.0);
    a0[(0, 0)] = f64::NAN;
    let e = divergence(&st, &a0, &Atmosphere::Fixed { density_kg_m3: RHO }).unwrap_err();
    assert!(is_nan_error(&e), "{e}");
}

#[test]
fn state_space_on_a_nan_rfa_is_an_error_naming_the_velocity() {
    let (sm, gaf) = section();
    let mut rfa = fit_gaf_set(&gaf, &RfaSettings::default()).unwrap();
    rfa.fits[0].minimum_state.d[1][0] = f64::NAN;
    let set = settings(Method::StateSpace);
    let input = FlutterInput {
        structure: &sm,
        gaf: &gaf,
        rfa: Some(&rfa),
        settings: &set,
    };
    let e = solve(&input, &|_, _, _| {}).unwrap_err();
    assert!(
        is_nan_error(&e) && e.to_string().contains("state_space at V = 40 m/s"),
        "{e}"
    );
}

/// The error a state-space solve of the section with these RFA fits ends in.
fn state_space_error(sm: &StructuralMatrices, gaf: &GafSet, rfa: &RfaSet) -> String {
    let set = settings(Method::StateSpace);
    let input = FlutterInput {
        structure: sm,
        gaf,
        rfa: Some(rfa),
        settings: &set,
    };
    solve(&input, &|_, _, _| {}).unwrap_err().to_string()
}

#[test]
fn singular_aero_augmented_mass_is_an_error_naming_the_velocity() {
    // A2 = M / (½ρb²) makes M − ½ρb² A2 = 0 at every velocity: before, the state matrix was filled
    // with NaN and handed to the eigen solver
    let (sm, gaf) = section();
    let mut rfa = fit_gaf_set(&gaf, &RfaSettings::default()).unwrap();
    let m = DMatrix::from_fn(2, 2, |i, j| sm.mass[i][j]);
    rfa.fits[0].minimum_state.a2 = real_rows(&(m / (0.5 * RHO)));
    let e = state_space_error(&sm, &gaf, &rfa);
    assert!(
        e.contains("state_space at V = 40 m/s") && e.contains("aero-augmented mass matrix") && e.contains("singular"),
        "{e}"
    );
    assert!(!e.contains("NaN"), "{e}");
}

#[test]
fn nearly_singular_aero_augmented_mass_is_an_error_too() {
    // M − ½ρb² A2 = S = c [[1, 1], [1, 1 + 1e-15]]: invertible in exact arithmetic, but its
    // condition (4e15) leaves no correct digit in the inverse
    let (sm, gaf) = section();
    let mut rfa = fit_gaf_set(&gaf, &RfaSettings::default()).unwrap();
    let m = DMatrix::from_fn(2, 2, |i, j| sm.mass[i][j]);
    let c = m[(1, 1)];
    let s = DMatrix::from_row_slice(2, 2, &[c, c, c, c * (1.0 + 1e-15)]);
    rfa.fits[0].minimum_state.a2 = real_rows(&((m - s) / (0.5 * RHO)));
    let e = state_space_error(&sm, &gaf, &rfa);
    assert!(
        e.contains("aero-augmented mass matrix") && e.contains("singular"),
        "{e}"
    );
}
