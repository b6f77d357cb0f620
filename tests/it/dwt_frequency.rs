//! The DWT flutter speed with ideal actuation in the frequency domain (Q_dwt = P Q_mm T e^{−iωτ}) on the paper
//! plate, solved two ways: the flutter stage's full p-k sweep on the Q_dwt GAF set, and the neutral-point
//! continuation from the reference (dwt_flutter::point). These agree as two solvers of one equation
//! (self-consistency); the analytic checks are that exact shapes at as many points as truth modes give the
//! reference back, and that every EfI set's loop error is what the continuation says.

use dwt::aero::GafSet;
use dwt::dwt_flutter::{FlutterPoint, NeutralPointSolver};
use dwt::equivalence::Equivalence;
use dwt::flutter::{gaf_spline::GafSpline, FlutterInput, Method, StructuralMatrices};
use dwt::placement::{efi_placement, Candidates};

struct Truth {
    modal: dwt::structure::modal_model::ModalModel,
    gaf: GafSet,
    structure: StructuralMatrices,
    settings: dwt::flutter::FlutterSettings,
}

fn truth(n_modes: usize) -> Truth {
    let lc = dwt::case::load("paper-plate", &[format!("aero.n_modes={n_modes}")]).unwrap();
    let modal = dwt::pipeline::modal_model(&lc).unwrap();
    let gaf = dwt::pipeline::gaf_set_for(&lc, &modal).unwrap();
    let mut settings = dwt::pipeline::flutter_settings(&lc).unwrap();
    settings.methods = vec![Method::Pk];
    let structure = StructuralMatrices::from_modal(&modal, gaf.n_modes);
    Truth {
        modal,
        gaf,
        structure,
        settings,
    }
}

fn pk(t: &Truth, gaf: &GafSet) -> dwt::flutter::Crossing {
    let input = FlutterInput {
        structure: &t.structure,
        gaf,
        rfa: None,
        settings: &t.settings,
    };
    let r = dwt::flutter::solve(&input, &|_, _, _| {}).unwrap();
    r.results[0].flutter.clone().expect("flutter in range")
}

#[test]
fn continuation_equals_the_pk_sweep_for_efi_loops_and_exact_shapes_give_the_reference() {
    let t = truth(10);
    let reference = pk(&t, &t.gaf);
    let st = t.structure.build().unwrap();
    let q: Vec<_> = (0..t.gaf.k.len()).map(|i| t.gaf.q_matrix(0, i)).collect();
    let spline = GafSpline::new(&t.gaf.k, &q).unwrap();
    let solver = NeutralPointSolver {
        m: &st.m,
        c: &st.c,
        k: &st.k,
        spline: &spline,
        b_ref_m: t.gaf.b_ref_m,
        density_kg_m3: reference.density_kg_m3,
    };
    let start = solver
        .refine(FlutterPoint {
            velocity_m_s: reference.velocity_m_s,
            omega_rad_s: 2.0 * std::f64::consts::PI * reference.frequency_hz,
        })
        .unwrap();
    assert!((start.velocity_m_s / reference.velocity_m_s - 1.0).abs() < 1e-8);
    assert!((start.frequency_hz() / reference.frequency_hz - 1.0).abs() < 1e-8);

    let cand = Candidates::out_of_plane(&t.modal, None).unwrap();
    let loop_for = |j: usize, m: usize| {
        let pl = efi_placement(&cand, j, m).unwrap();
        let rows: Vec<usize> = pl.node_ids().iter().map(|&id| cand.index_of(id).unwrap()).collect();
        let phi_j = cand.phi.select_rows(&rows).columns(0, 10).into_owned();
        Equivalence::new(&phi_j, &phi_j.columns(0, m).into_owned()).unwrap()
    };
    // 10 points resolving all 10 truth modes: T = I, P = I, so the loop is the truth
    let full = loop_for(10, 10);
    assert!((&full.t - nalgebra::DMatrix::<f64>::identity(10, 10)).norm() < 1e-9);
    let v = solver.dwt_point(start, &full, 0.0).unwrap();
    assert!((v.velocity_m_s / start.velocity_m_s - 1.0).abs() < 1e-9, "{v:?}");

    for j in 2..=5 {
        let eq = loop_for(j, j);
        let swept = pk(&t, &eq.dwt_gaf_set(&t.gaf).unwrap());
        let cont = solver.dwt_point(start, &eq, 0.0).unwrap();
        let rel = cont.velocity_m_s / swept.velocity_m_s - 1.0;
        assert!(
            rel.abs() < 1e-6,
            "j = {j}: continuation {cont:?} vs p-k {} m/s",
            swept.velocity_m_s
        );
        assert!((cont.frequency_hz() / swept.frequency_hz - 1.0).abs() < 1e-6);
        println!(
            "j = {j} EfI points {:?}: DWT {:.3} m/s ({:+.3} % against the 10-mode reference {:.3} m/s)",
            eq.n_points,
            swept.velocity_m_s,
            100.0 * (swept.velocity_m_s / reference.velocity_m_s - 1.0),
            reference.velocity_m_s
        );
    }
}
