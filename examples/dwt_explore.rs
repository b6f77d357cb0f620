use dwt::equivalence::{noise::perturbed_shapes, Equivalence};
use dwt::placement::{efi_placement, spillover_placement, Candidates, FlutterTarget, SpilloverSettings};
fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let n_truth: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let sets = vec![format!("aero.n_modes={n_truth}")];
    let lc = dwt::case::load("paper-plate", &sets)?;
    let modal = dwt::pipeline::modal_model(&lc)?;
    let gaf = dwt::pipeline::gaf_set_for(&lc, &modal)?;
    let mut settings = dwt::pipeline::flutter_settings(&lc)?;
    settings.methods = vec![dwt::flutter::Method::Pk];
    let structure = dwt::flutter::StructuralMatrices::from_modal(&modal, gaf.n_modes);
    let nop = |_: &str, _: usize, _: usize| {};
    let solve = |g: &dwt::aero::GafSet| -> anyhow::Result<Option<(f64, f64)>> {
        let r = dwt::flutter::solve(
            &dwt::flutter::FlutterInput {
                structure: &structure,
                gaf: g,
                rfa: None,
                settings: &settings,
            },
            &nop,
        )?;
        Ok(r.results[0].flutter.as_ref().map(|c| (c.velocity_m_s, c.frequency_hz)))
    };
    let t0 = std::time::Instant::now();
    let r = dwt::flutter::solve(
        &dwt::flutter::FlutterInput {
            structure: &structure,
            gaf: &gaf,
            rfa: None,
            settings: &settings,
        },
        &nop,
    )?;
    println!("one p-k solve {:.3} s", t0.elapsed().as_secs_f64());
    let fl = r.results[0].flutter.clone().unwrap();
    let reference = (fl.velocity_m_s, fl.frequency_hz);
    println!(
        "truth {} modes: reference {:.3} m/s {:.3} Hz",
        gaf.n_modes, reference.0, reference.1
    );
    let st = structure.build()?;
    let mi = gaf
        .mach
        .iter()
        .position(|m| (m - settings.mach[0]).abs() < 1e-12)
        .unwrap();
    let q: Vec<_> = (0..gaf.k.len()).map(|i| gaf.q_matrix(mi, i)).collect();
    let spline = dwt::flutter::gaf_spline::GafSpline::new(&gaf.k, &q)?;
    let cand = Candidates::out_of_plane(&modal, None)?;
    let nps = dwt::dwt_flutter::NeutralPointSolver {
        m: &st.m,
        c: &st.c,
        k: &st.k,
        spline: &spline,
        b_ref_m: gaf.b_ref_m,
        density_kg_m3: fl.density_kg_m3,
    };
    let start = nps
        .refine(dwt::dwt_flutter::FlutterPoint {
            velocity_m_s: fl.velocity_m_s,
            omega_rad_s: 2.0 * std::f64::consts::PI * fl.frequency_hz,
        })
        .unwrap();
    let target = FlutterTarget {
        solver: dwt::dwt_flutter::NeutralPointSolver {
            m: &st.m,
            c: &st.c,
            k: &st.k,
            spline: &spline,
            b_ref_m: gaf.b_ref_m,
            density_kg_m3: fl.density_kg_m3,
        },
        reference: start,
        n_modes: gaf.n_modes,
    };
    println!(
        "refined reference {:.6} m/s {:.6} Hz (p-k {:.6} {:.6})",
        start.velocity_m_s,
        start.frequency_hz(),
        fl.velocity_m_s,
        fl.frequency_hz
    );
    let eval = |rows: &[usize], m: usize| -> anyhow::Result<(f64, f64, f64)> {
        let phi_j = cand.phi.select_rows(rows).columns(0, gaf.n_modes).into_owned();
        let hat = phi_j.columns(0, m).into_owned();
        let eq = Equivalence::new(&phi_j, &hat)?;
        let t = std::time::Instant::now();
        let map = |q: &nalgebra::DMatrix<dwt::aero::C64>, _w: f64| {
            let m = eq.n_aero_modes;
            eq.p.map(dwt::aero::C64::from) * q.view((0, 0), (m, m)) * eq.t.map(dwt::aero::C64::from)
        };
        let cont = nps.continue_to(start, &map);
        let fo = cont
            .map(|p| 100.0 * (p.velocity_m_s / reference.0 - 1.0))
            .unwrap_or(f64::NAN);
        eprintln!("continuation {:.2} ms", 1e3 * t.elapsed().as_secs_f64());
        let v = solve(&eq.dwt_gaf_set(&gaf)?)?
            .map(|x| 100.0 * (x.0 / reference.0 - 1.0))
            .unwrap_or(f64::NAN);
        let mut noisy = vec![];
        for seed in 100..120 {
            let eqn = Equivalence::new(&phi_j, &perturbed_shapes(&hat, 0.10, seed))?;
            if let Some((vv, _)) = solve(&eqn.dwt_gaf_set(&gaf)?)? {
                noisy.push(100.0 * (vv / reference.0 - 1.0));
            }
        }
        let mabs = noisy.iter().map(|x| x.abs()).sum::<f64>() / noisy.len().max(1) as f64;
        Ok((v, fo, mabs))
    };
    for j in 2..=6 {
        let m = j
            .min(n_truth)
            .min(args.get(2).and_then(|s| s.parse().ok()).unwrap_or(j));
        let pl = efi_placement(&cand, j, m)?;
        let rows: Vec<usize> = pl.points.iter().map(|p| cand.index_of(p.node_id).unwrap()).collect();
        let (v, fo, mabs) = eval(&rows, m)?;
        println!(
            "EfI   j {j} m {m}: {:?} cond {:.2}: p-k {:+.3} % continuation {:+.4} %; 10% noise mean|e| {:.2} %",
            pl.node_ids(),
            pl.cond_phi_j,
            v,
            fo,
            mabs
        );
        let t = std::time::Instant::now();
        let sp = spillover_placement(&cand, &pl, &target, &SpilloverSettings::default())?;
        let rows: Vec<usize> = sp
            .placement
            .points
            .iter()
            .map(|p| cand.index_of(p.node_id).unwrap())
            .collect();
        let (v, fo, mabs) = eval(&rows, m)?;
        println!("spill j {j} m {m}: {:?} cond {:.2}: p-k {:+.3} % continuation {:+.4} %; 10% noise mean|e| {:.2} % (score {:.4} -> {:.4}, {} passes, {:.2} s)", sp.placement.node_ids(), sp.placement.cond_phi_j, v, fo, mabs, sp.start_score, sp.score, sp.passes, t.elapsed().as_secs_f64());
    }
    Ok(())
}
