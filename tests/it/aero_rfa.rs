//! Generalised forces of the paper plate and their rational function approximations.

use dwt::aero::rfa::{fit_gaf_set, GafTable, MinimumStateFit, RfaSettings, RogerFit};
use dwt::aero::{AeroError, GafSet, C64};

fn paper_plate_gaf() -> (GafSet, RfaSettings) {
    let lc = dwt::case::load("paper-plate", &[]).unwrap();
    let a = dwt::pipeline::aero_section(&lc).unwrap().clone();
    (dwt::pipeline::gaf_set(&lc).unwrap(), a.rfa)
}

fn table(g: &GafSet) -> GafTable {
    GafTable {
        k: g.k.clone(),
        q: (0..g.k.len()).map(|i| g.q_matrix(0, i)).collect(),
        k_weights: None,
    }
}

#[test]
fn paper_plate_gafs_are_physical() {
    let (g, _) = paper_plate_gaf();
    assert_eq!(g.format, "dwt-gaf/1");
    assert_eq!((g.n_modes, g.n_boxes), (6, 200));
    let q0 = g.q_matrix(0, 0);
    // steady: real
    assert!(q0.iter().all(|v| v.im.abs() < 1e-12 * q0.norm()));
    // aerodynamic damping of first bending and first torsion: Im Q_ii < 0 for k > 0 (a higher
    // torsion mode with its nodal line far aft may be negatively damped at low k, as a section
    // pitching about an axis behind 3/4 chord is)
    for i in 1..g.k.len() {
        let q = g.q_matrix(0, i);
        for m in 0..2 {
            assert!(q[(m, m)].im < 0.0, "k {} mode {m}: Q_mm = {}", g.k[i], q[(m, m)]);
        }
    }
}

/// With 4 lag states the minimum-state fit of the paper plate's Q is within 2 % on every
/// significant element; Roger with the same lags is reported beside it.
#[test]
fn minimum_state_fit_of_the_paper_plate_is_within_two_percent() {
    let (g, settings) = paper_plate_gaf();
    assert_eq!(settings.n_lags, 4);
    let set = fit_gaf_set(&g, &settings).unwrap();
    let f = &set.fits[0];
    let ms = &f.minimum_state.report;
    let ro = &f.roger.report;
    println!(
        "lags {:?}: minimum-state max {:.3} % rms {:.3} % at {:?} ({} iterations); Roger max {:.3} % rms {:.3} %",
        f.minimum_state.lags,
        100.0 * ms.worst_max_rel_error,
        100.0 * ms.worst_rms_rel_error,
        ms.worst_element,
        ms.iterations,
        100.0 * ro.worst_max_rel_error,
        100.0 * ro.worst_rms_rel_error
    );
    assert!(ms.worst_max_rel_error < 0.02, "{}", ms.worst_max_rel_error);
    assert_eq!(f.roger.lags, f.minimum_state.lags);
    assert!(ro.worst_max_rel_error.is_finite());
    // A0 = Q(0) exactly
    let q0 = g.q_matrix(0, 0);
    let e0 = f.minimum_state.eval(0.0);
    assert!((e0 - q0).iter().all(|v| v.norm() < 1e-12 * (1.0 + v.norm())));
    // the time-domain model gives back q∞ Q̃(i ω b/V)
    let (v, rho) = (259.0, 0.82);
    let ss = f.minimum_state.state_space(v, rho, g.b_ref_m);
    let omega = 2.0 * std::f64::consts::PI * 11.0;
    let h = ss.response(omega);
    let want = f.minimum_state.eval(omega * g.b_ref_m / v) * C64::new(0.5 * rho * v * v, 0.0);
    assert!((h - &want).norm() < 1e-10 * want.norm());
    assert_eq!(ss.lag_rates_1_s.len(), 4);
    assert!(ss.lag_rates_1_s.iter().all(|&r| r < 0.0), "stable lags");
    // serde round trip of what later stages read
    let text = serde_json::to_string(&set).unwrap();
    let back = dwt::aero::rfa::RfaSet::from_json_str(&text).unwrap();
    let mut bad = set.clone();
    bad.fits[0].minimum_state.d[2].push(1.0);
    let e = dwt::aero::rfa::RfaSet::from_json_str(&serde_json::to_string(&bad).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("fits[1].minimum_state.d = matrix: must be 6 x 4"), "{e}");
    assert_eq!(back.fits[0].minimum_state.lags, f.minimum_state.lags);
    let back = GafSet::from_json_str(&serde_json::to_string(&g).unwrap()).unwrap();
    let mut bad = g.clone();
    bad.q[0][3].re.pop();
    let e = GafSet::from_json_str(&serde_json::to_string(&bad).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("q[1][4] = matrix: must be 6 x 6"), "{e}");
    assert_eq!((back.n_modes, back.k.clone()), (g.n_modes, g.k.clone()));
    assert!((back.q_matrix(0, 5) - g.q_matrix(0, 5)).norm() < 1e-12 * g.q_matrix(0, 5).norm());
}

#[test]
fn roger_with_more_lags_fits_better_and_given_lags_are_used() {
    let (g, mut s) = paper_plate_gaf();
    let t = table(&g);
    let two = RogerFit::fit(&t, &[0.2, 0.6], &s).unwrap();
    let four = RogerFit::fit(&t, &[0.1, 0.25, 0.5, 0.9], &s).unwrap();
    assert!(four.report.worst_rms_rel_error < two.report.worst_rms_rel_error);
    s.n_lags = 2;
    s.lags = Some(vec![0.2, 0.6]);
    let set = fit_gaf_set(&g, &s).unwrap();
    assert_eq!(set.fits[0].minimum_state.lags, vec![0.2, 0.6]);
}

#[test]
fn iterative_fit_fails_in_the_return_type() {
    let (g, mut s) = paper_plate_gaf();
    s.max_iterations = 1;
    s.tolerance = 1e-15;
    let e = MinimumStateFit::fit(&table(&g), &[0.2, 0.4, 0.7, 1.0], &s).unwrap_err();
    assert!(matches!(e, AeroError::NoConvergence { iterations: 1, .. }), "{e}");
}

#[test]
fn rfa_needs_k_zero_and_enough_frequencies() {
    let (g, s) = paper_plate_gaf();
    let mut t = table(&g);
    t.k.remove(0);
    t.q.remove(0);
    let e = RogerFit::fit(&t, &[0.3], &s).unwrap_err().to_string();
    assert!(e.contains("start at 0"), "{e}");
    let t = GafTable {
        k: vec![0.0, 0.1, 0.2],
        q: table(&g).q[..3].to_vec(),
        k_weights: None,
    };
    let e = RogerFit::fit(&t, &[0.1, 0.2, 0.3, 0.4], &s).unwrap_err().to_string();
    assert!(e.contains("too few"), "{e}");
}

/// The loop's aero model judges a fit by its errors: `fit_lenient` keeps the first pass that `fit` refuses
/// for want of convergence, and its report says how good it is (the same fit, one pass, 1 iteration).
#[test]
fn lenient_fit_keeps_an_unconverged_first_pass_with_its_report() {
    let (g, mut s) = paper_plate_gaf();
    s.max_iterations = 1;
    s.tolerance = 1e-15;
    let lags = [0.2, 0.4, 0.7, 1.0];
    assert!(MinimumStateFit::fit(&table(&g), &lags, &s).is_err());
    let f = MinimumStateFit::fit_lenient(&table(&g), &lags, &s).unwrap();
    assert_eq!(f.report.iterations, 1);
    assert!(f.report.worst_max_rel_error.is_finite() && f.report.worst_max_rel_error > 0.0);
    // with room to converge the strict fit succeeds and is at least as good
    s.max_iterations = 20_000;
    s.tolerance = 1e-7;
    let c = MinimumStateFit::fit(&table(&g), &lags, &s).unwrap();
    assert!(c.report.worst_max_rel_error <= f.report.worst_max_rel_error);
}

/// The state-space reference never reports as flutter what only its RFA's extrapolation shows: on the paper
/// plate (RFA fitted to k ≤ 0.6) the branch of mode 6 is unstable from the first speed at k up to about 3.9,
/// which the run must name as beyond the k list, while its flutter point stays the p-k one (within 0.5 %).
#[test]
fn state_space_names_branches_unstable_beyond_its_fit() {
    let lc = dwt::case::load("paper-plate", &[r#"flutter.methods=["pk","state_space"]"#.to_string()]).unwrap();
    let run = dwt::pipeline::flutter(&lc, &|_, _, _| {}).unwrap();
    let r = &run.report.results;
    let (pk, ss) = (r[0].flutter.as_ref().unwrap(), r[1].flutter.as_ref().unwrap());
    assert!(ss.k_in_list && ss.reduced_frequency <= 0.6);
    assert!(
        (ss.velocity_m_s / pk.velocity_m_s - 1.0).abs() < 0.005,
        "{} against {}",
        ss.velocity_m_s,
        pk.velocity_m_s
    );
    assert!(
        r[1].warnings
            .iter()
            .any(|w| w.contains("branch of mode 6") && w.contains("extrapolation, not flutter")),
        "{:?}",
        r[1].warnings
    );
}
