//! The DWT loop as a dynamic system (closed_loop): the frequency-domain answer (exact aero), the eigenvalues of
//! the linear loop (minimum-state aero, Padé delay) and the time-domain detection against each other.

use dwt::closed_loop::detect::{bisect, growth_rate, DetectSettings};
use dwt::closed_loop::time_domain::{TimeLoop, TimeSettings, Velocity};
use dwt::closed_loop::{self, SignalPath};
use dwt::dwt_flutter::{loops, LoopSpec};
use dwt::pipeline::dwt_loop::{choose_points, loop_setup, LoopSetup};
use std::sync::OnceLock;

fn paper() -> &'static LoopSetup {
    static S: OnceLock<LoopSetup> = OnceLock::new();
    S.get_or_init(|| loop_setup(&dwt::case::load("paper-plate", &[]).unwrap()).unwrap())
}

fn spec(j: usize) -> LoopSpec {
    let s = paper();
    let p = choose_points(s, None, j, j, dwt::case::loop_section::PlacementChoice::Efi).unwrap();
    LoopSpec::nominal(p.node_ids(), j)
}

fn ideal(sp: &LoopSpec, path: SignalPath) -> closed_loop::LinearLoop {
    let s = paper();
    let aero = s.loop_aero(sp.aero_modes).unwrap();
    closed_loop::ideal(&s.truth, &s.candidates, sp, &aero, path).unwrap()
}

/// The loop of `sp` with Table-1 exciters at its points under the H∞ controller designed for them.
fn controlled(sp: &LoopSpec, path: SignalPath) -> (closed_loop::LinearLoop, dwt::control::ControllerDesign) {
    let s = paper();
    let aero = s.loop_aero(sp.aero_modes).unwrap();
    let (rig, design) = s.loop_controller(sp).unwrap();
    let lin = closed_loop::controlled(&s.truth, &s.candidates, sp, &aero, path, &rig, &design.controller).unwrap();
    (lin, design)
}

fn frequency(sp: &LoopSpec, path: &SignalPath) -> f64 {
    let s = paper();
    let eq = loops::equivalence(&s.truth, &s.candidates, sp).unwrap();
    closed_loop::frequency::onset(&s.truth, &eq, path, None)
        .unwrap()
        .velocity_m_s
}

fn time_speed(
    lin: &closed_loop::LinearLoop,
    controller: Option<&dwt::control::discretise::DiscreteController>,
    noise: f64,
    seed: u64,
) -> f64 {
    let s = paper();
    let mut tl = TimeLoop::new(lin, controller, 1e-4).unwrap();
    let ts = TimeSettings {
        sensor_noise: noise,
        seed,
        ..TimeSettings::default()
    };
    bisect(&mut tl, s.truth.start.velocity_m_s, &ts, &DetectSettings::default())
        .unwrap()
        .velocity_m_s
}

/// The first check: frequency-domain p-k on Q_dwt (exact DLM aero, no RFA), the eigenvalues of the
/// linear loop (minimum-state aero), and the time-domain detection (10 kHz stepping, growth rate, bisection)
/// agree within 0.5 % for every number of points. The frequency answer shares nothing with the other two
/// but the structure and the GAF table; the time answer brackets from the truth's reference, not from the
/// eigenvalues.
#[test]
fn three_answers_agree_without_noise_or_delay() {
    let s = paper();
    let v = &s.truth.settings.velocities_m_s;
    for j in 2..=5 {
        let sp = spec(j);
        let path = SignalPath::delay(0.0);
        let f = frequency(&sp, &path);
        let lin = ideal(&sp, path);
        let e = lin.onset(v[0], v[v.len() - 1], 80).unwrap().unwrap();
        assert_eq!(e.kind, "flutter");
        let t = time_speed(&lin, None, 0.0, 1);
        println!("j {j}: frequency {f:.3}, eigen {:.3}, time {t:.3} m/s", e.velocity_m_s);
        assert!(
            (e.velocity_m_s / f - 1.0).abs() < 5e-3,
            "j {j}: eigen {} vs frequency {f}",
            e.velocity_m_s
        );
        assert!((t / f - 1.0).abs() < 5e-3, "j {j}: time {t} vs frequency {f}");
    }
}

/// With the H∞ controller and Table-1 exciters: eigenvalues and time-domain detection agree within 1 %, and
/// the shift from the ideal loop is what the force loop's tracking explains: the frequency-domain loop with
/// f = T(iω) f_ref (T from the controller design's plant and controller, an independent evaluation) moves by
/// the same amount.
#[test]
fn controlled_loop_is_the_ideal_one_through_the_force_tracking() {
    let s = paper();
    let v = &s.truth.settings.velocities_m_s;
    let sp = spec(4);
    let path = SignalPath::delay(0.0);
    let (lin_c, design) = controlled(&sp, path);
    let e_c = lin_c.onset(v[0], v[v.len() - 1], 80).unwrap().unwrap().velocity_m_s;
    let t_c = time_speed(&lin_c, Some(&design.discrete), 0.0, 1);
    assert!((t_c / e_c - 1.0).abs() < 1e-2, "time {t_c} vs eigen {e_c}");
    let e_i = ideal(&sp, path)
        .onset(v[0], v[v.len() - 1], 80)
        .unwrap()
        .unwrap()
        .velocity_m_s;
    let eq = loops::equivalence(&s.truth, &s.candidates, &sp).unwrap();
    let f_i = closed_loop::frequency::onset(&s.truth, &eq, &path, None)
        .unwrap()
        .velocity_m_s;
    let f_c = closed_loop::frequency::onset(&s.truth, &eq, &path, Some((&design.plant, &design.controller)))
        .unwrap()
        .velocity_m_s;
    println!("ideal: eigen {e_i:.3} frequency {f_i:.3}; controlled: eigen {e_c:.3} time {t_c:.3} frequency with T(iω) {f_c:.3}");
    // the controller moves the speed (it is not a no-op) and the tracking explains the move to 0.02 % of V
    assert!((e_c - e_i).abs() > 1e-4 * e_i, "controlled {e_c} equals ideal {e_i}");
    assert!(
        ((e_c - e_i) - (f_c - f_i)).abs() < 2e-4 * e_i,
        "eigen moved {} but tracking explains {}",
        e_c - e_i,
        f_c - f_i
    );
}

/// The loop's aero model is stable at every speed of the range (lags > 0 at any V), the ideal loop has no
/// unstable root anywhere below its flutter speed (no spurious branch from the RFA's tail), and the
/// time-domain loop at half the reference speed decays from the pluck.
#[test]
fn the_loop_is_stable_below_flutter_and_decays_at_half_speed() {
    let s = paper();
    let sp = spec(4);
    let lin = ideal(&sp, SignalPath::delay(0.0));
    assert!(lin.aero.fit.lags.iter().all(|&g| g > 0.0), "{:?}", lin.aero.fit.lags);
    let v_lo = s.truth.settings.velocities_m_s[0];
    let v_f = lin.onset(v_lo, 500.0, 80).unwrap().unwrap().velocity_m_s;
    for i in 0..60 {
        let v = v_lo + (0.995 * v_f - v_lo) * i as f64 / 59.0;
        let a = lin.abscissa(v).unwrap();
        assert!(
            a.growth_rate_1_s < 0.0,
            "unstable root at {v:.1} m/s, {:.1} Hz",
            a.frequency_hz
        );
        let aero = lin.aero.block(&lin.eq, v, lin.density_kg_m3);
        assert!(aero.poles("aero").unwrap().iter().all(|p| p.re < 0.0));
    }
    let mut tl = TimeLoop::new(&lin, None, 1e-4).unwrap();
    let rec = tl.run(
        Velocity::Constant(0.5 * s.truth.start.velocity_m_s),
        30_000,
        &TimeSettings::default(),
    );
    let d = &rec.displacement_m;
    let peak = |r: &[f64]| r.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(
        peak(&d[d.len() - 2000..]) < 1e-3 * peak(&d[..2000]),
        "no decay at half speed"
    );
    assert!(growth_rate(&rec, &DetectSettings::default()) < -1.0);
}

/// 10 % white sensor noise (ε × each sensor's RMS) moves the detected speed by little: the mean over three
/// seeds within 0.5 % of the noise-free detection, and each run within 1 %.
#[test]
fn sensor_noise_barely_moves_the_detected_speed() {
    let sp = spec(4);
    let lin = ideal(&sp, SignalPath::delay(0.0));
    let clean = time_speed(&lin, None, 0.0, 1);
    let noisy: Vec<f64> = (1..=3).map(|seed| time_speed(&lin, None, 0.1, seed)).collect();
    let mean = noisy.iter().sum::<f64>() / 3.0;
    println!("clean {clean:.3}, noisy {noisy:.3?}");
    assert!((mean / clean - 1.0).abs() < 5e-3);
    assert!(noisy.iter().all(|v| (v / clean - 1.0).abs() < 1e-2));
}

/// A delay of 1 ms: the Padé eigenvalues, the exact e^{−iωτ} of the frequency domain and the time loop's
/// 10-sample shift register agree within 0.5 %; a delay that is not whole loop samples is refused by name.
#[test]
fn a_delay_is_the_same_in_all_three_and_must_be_whole_samples() {
    let s = paper();
    let mut sp = spec(4);
    sp.delay_s = 1e-3;
    let path = SignalPath::delay(1e-3);
    let f = frequency(&sp, &path);
    let lin = ideal(&sp, path);
    let v = &s.truth.settings.velocities_m_s;
    let e = lin.onset(v[0], v[v.len() - 1], 80).unwrap().unwrap();
    let t = time_speed(&lin, None, 0.0, 1);
    println!(
        "1 ms: frequency {f:.3}, eigen {:.3} ({}), time {t:.3}",
        e.velocity_m_s, e.kind
    );
    assert!((e.velocity_m_s / f - 1.0).abs() < 5e-3 && (t / f - 1.0).abs() < 5e-3);
    let odd = ideal(&sp, SignalPath::delay(1.05e-4));
    let err = TimeLoop::new(&odd, None, 1e-4).err().unwrap().to_string();
    assert!(
        err.contains("loop.delay_ms") && err.contains("0.105") && err.contains("whole samples"),
        "{err}"
    );
}

/// The paper's experiment (Sect. 5): two exciters on the clamped 1.2 × 0.7 × 0.005 m plate. The paper's DWT
/// brackets the flutter speed between 207 and 213 m/s (Fig. 17); ours (frequency domain, exact aero) lands
/// inside, and the eigenvalues agree within 0.5 %. The time-domain loop samples its sensors as a real-time
/// computer does (the acceleration sees the force held over the last step): on this light plate that
/// latency moves the speed by an amount first order in the step, which halving the step halves.
#[test]
fn the_experimental_plate_flutters_inside_the_papers_bracket() {
    let s = loop_setup(&dwt::case::load("experimental-plate", &[]).unwrap()).unwrap();
    let sp = LoopSpec::nominal(vec![44, 48], 2);
    let eq = loops::equivalence(&s.truth, &s.candidates, &sp).unwrap();
    let path = SignalPath::delay(0.0);
    let f = closed_loop::frequency::onset(&s.truth, &eq, &path, None)
        .unwrap()
        .velocity_m_s;
    assert!((207.0..=213.0).contains(&f), "DWT {f} m/s outside the paper's 207-213");
    let aero = s.loop_aero(2).unwrap();
    let lin = closed_loop::ideal(&s.truth, &s.candidates, &sp, &aero, path).unwrap();
    let e = lin.onset(100.0, 400.0, 80).unwrap().unwrap().velocity_m_s;
    assert!((e / f - 1.0).abs() < 5e-3, "eigen {e} vs frequency {f}");
    let at = |dt: f64| {
        let mut tl = TimeLoop::new(&lin, None, dt).unwrap();
        let ts = TimeSettings {
            step_s: dt,
            ..TimeSettings::default()
        };
        bisect(&mut tl, s.truth.start.velocity_m_s, &ts, &DetectSettings::default())
            .unwrap()
            .velocity_m_s
    };
    let (t1, t2) = (at(1e-4), at(5e-5));
    println!("experimental plate: frequency {f:.3}, eigen {e:.3}, time 10 kHz {t1:.3}, 20 kHz {t2:.3}");
    assert!((t1 / e - 1.0).abs() < 1e-2, "10 kHz {t1} vs eigen {e}");
    let ratio = (t2 - e) / (t1 - e);
    assert!(
        (0.35..0.65).contains(&ratio),
        "latency error not first order in the step: {t1} → {t2} (eigen {e})"
    );
    // Fig. 17: a pluck decays at 207 m/s and grows at 213 m/s
    let mut tl = TimeLoop::new(&lin, None, 1e-4).unwrap();
    let ds = DetectSettings::default();
    let g =
        |tl: &mut TimeLoop, v: f64| growth_rate(&tl.run(Velocity::Constant(v), 60_000, &TimeSettings::default()), &ds);
    assert!(g(&mut tl, 207.0) < 0.0 && g(&mut tl, 213.0) > 0.0);
}

/// The RFA's time-domain aero model as an LTI block reproduces its own frequency response q∞ Q̃(iωb/V)
/// when driven by [q; iωq; −ω²q], and the loop's aero block is that model through eqs 27-28.
#[test]
fn the_aero_models_lti_forms_agree_with_their_responses() {
    use nalgebra::{Complex, DMatrix};
    let s = paper();
    let aero = s.loop_aero(4).unwrap();
    let (v, rho) = (200.0, s.truth.reference.density_kg_m3);
    let ss = aero.fit.state_space(v, rho, aero.b_ref_m);
    let lti = ss.lti();
    for w in [5.0, 50.0, 300.0] {
        let i = DMatrix::<Complex<f64>>::identity(4, 4);
        let drive = DMatrix::from_fn(12, 4, |r, c| {
            let z = i[(r % 4, c)];
            match r / 4 {
                0 => z,
                1 => z * Complex::new(0.0, w),
                _ => z * (-w * w),
            }
        });
        let h = lti.eval(Complex::new(0.0, w)).unwrap() * drive;
        let want = ss.response(w);
        assert!((h - &want).norm() < 1e-9 * want.norm(), "ω = {w}");
    }
    // the loop's block is F (that model) E on the point motions
    let eq = loops::equivalence(&s.truth, &s.candidates, &spec(4)).unwrap();
    let block = aero.block(&eq, v, rho);
    let w = 40.0;
    let to_modal = DMatrix::from_fn(12, 12, |r, c| {
        if r / 4 == c / 4 {
            Complex::new(eq.estimator[(r % 4, c % 4)], 0.0)
        } else {
            Complex::new(0.0, 0.0)
        }
    });
    let want = eq.force_map.map(|x| Complex::new(x, 0.0)) * lti.eval(Complex::new(0.0, w)).unwrap() * to_modal;
    let got = block.eval(Complex::new(0.0, w)).unwrap();
    assert!((got - &want).norm() < 1e-9 * want.norm());
}

/// A designed loop written as JSON and read back (what an FMU's resources will hold) steps exactly like the
/// loop it came from; a file of another format is refused by name.
#[test]
fn a_loop_design_round_trips_through_json() {
    use dwt::closed_loop::design::LoopDesign;
    let sp = spec(4);
    let (lin, design) = controlled(&sp, SignalPath::delay(2e-4));
    let d = LoopDesign::new(
        "paper-plate",
        sp.points.clone(),
        lin,
        Some(design.discrete.clone()),
        1e-4,
    );
    let back = LoopDesign::from_json(&d.to_json().unwrap()).unwrap();
    let v = Velocity::Constant(240.0);
    let a = d.time_loop().unwrap().run(v, 5000, &TimeSettings::default());
    let b = back.time_loop().unwrap().run(v, 5000, &TimeSettings::default());
    assert_eq!(a.displacement_m, b.displacement_m);
    assert!(a.displacement_m.iter().any(|x| *x != 0.0));
    let wrong = d.to_json().unwrap().replace("dwt-loop-design/1", "dwt-loop-design/0");
    let e = LoopDesign::from_json(&wrong).err().unwrap().to_string();
    assert!(e.contains("format") && e.contains("dwt-loop-design/1"), "{e}");
}

/// Stepping sample by sample equals a run; a state saved mid-run and restored (into another instance of the
/// same design) continues exactly, sensor noise stream included; a state of another loop is refused.
#[test]
fn a_stepped_loop_saves_and_restores_its_state() {
    let sp = spec(4);
    let (lin, design) = controlled(&sp, SignalPath::delay(3e-4));
    let mut a = TimeLoop::new(&lin, Some(&design.discrete), 1e-4).unwrap();
    let ts = TimeSettings::default();
    let v = 250.0;
    let run = a.run(Velocity::Constant(v), 4000, &ts);
    let sd = vec![1e-6; 12];
    a.start(&ts);
    let mut stepped = Vec::new();
    for _ in 0..4000 {
        a.step(v, None);
        stepped.extend_from_slice(a.last().displacement_m);
    }
    assert_eq!(stepped, run.displacement_m);
    // with noise: save at 2000, go on to 4000, restore into a fresh instance and go on again
    a.start(&ts);
    for _ in 0..2000 {
        a.step(v, Some(&sd));
    }
    let saved = a.save();
    let json = serde_json::to_string(&saved).unwrap();
    let mut tail_a = Vec::new();
    for _ in 0..2000 {
        a.step(v, Some(&sd));
        tail_a.extend_from_slice(a.last().displacement_m);
    }
    let mut b = TimeLoop::new(&lin, Some(&design.discrete), 1e-4).unwrap();
    b.restore(&serde_json::from_str(&json).unwrap()).unwrap();
    let mut tail_b = Vec::new();
    for _ in 0..2000 {
        b.step(v, Some(&sd));
        tail_b.extend_from_slice(b.last().displacement_m);
    }
    assert_eq!(tail_a, tail_b);
    let ideal = ideal(&sp, SignalPath::delay(0.0));
    let mut c = TimeLoop::new(&ideal, None, 1e-4).unwrap();
    assert!(c.restore(&saved).is_err());
}
