//! The linear DWT loop (closed_loop::linear) against the frequency-domain loop and against its own pieces.

use dwt::closed_loop::{self, LoopAero, SignalPath};
use dwt::dwt_flutter::{loops, LoopSpec};
use dwt::pipeline::dwt_loop::{choose_points, loop_setup, LoopSetup};
use nalgebra::DMatrix;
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

#[test]
fn diagnose() {
    let s = paper();
    let kfull = 0.6;
    let nl: usize = std::env::var("NL").unwrap().parse().unwrap();
    for j in 2..=5 {
        let sp = spec(j);
        let f = loops::solve(&s.truth, &s.candidates, &sp).unwrap();
        let mut rfa = s.rfa.clone();
        rfa.n_lags = nl;
        rfa.max_iterations = 20000;
        if let Ok(g) = std::env::var("G0") {
            let (g0, g1): (f64, f64) = (g.parse().unwrap(), std::env::var("G1").unwrap().parse().unwrap());
            rfa.lags = Some((0..nl).map(|i| g0 * (g1 / g0).powf(i as f64 / (nl - 1) as f64)).collect());
        }
        let t0 = std::time::Instant::now();
        let Ok(aero) = LoopAero::fit(&s.truth.gaf, s.truth.mach, j, &rfa, kfull) else { println!("j {j} no conv"); continue };
        let tf = t0.elapsed().as_secs_f64();
        let m = aero.fit.clone();
        let mut worst: f64 = 0.0;
        for &k in &[0.2, 0.3, 0.4, 0.5] {
            let q = s.truth.spline.value(k).view((0, 0), (j, j)).into_owned();
            worst = worst.max((&q - m.eval(k)).norm() / q.norm());
        }
        let lin = closed_loop::ideal(&s.truth, &s.candidates, &sp, &aero, SignalPath::delay(0.0)).unwrap();
        let on = lin.onset(100.0, 500.0, 80);
        let fv = f.flutter_speed_m_s.unwrap();
        match on {
            Ok(Some(o)) => println!("j {j} nl {nl}: fit {tf:.2}s lags {:.3?} err {worst:.4}; eigen {:.2} {:.3} Hz freq {fv:.2} {:.3} Hz: {:+.3} %", m.lags, o.velocity_m_s, o.frequency_hz, f.flutter_frequency_hz.unwrap(), 100.0*(o.velocity_m_s/fv-1.0)),
            other => println!("j {j}: {other:?}"),
        }
    }
}

#[test]
fn print_q() {
    let s = paper();
    for (i, &k) in s.truth.gaf.k.iter().enumerate() {
        let q = s.truth.gaf.q_matrix(0, i);
        println!("k {k:.3}: Q11 {:.3e} Q22 {:.3e} Q12 {:.3e} Q44 {:.3e}  Q10,10 {:.3e}", q[(0,0)], q[(1,1)], q[(0,1)], q[(3,3)], q[(9,9)]);
    }
}

#[test]
fn roger_diag() {
    use dwt::aero::rfa::{GafTable, RogerFit};
    let s = paper();
    let g = &s.truth.gaf;
    for narrow in [true, false] {
        let nk = if narrow { 10 } else { g.k.len() };
        let table = GafTable {
            k: g.k[..nk].to_vec(),
            q: (0..nk).map(|i| g.q_matrix(0, i).view((0, 0), (4, 4)).into_owned()).collect(),
            k_weights: None,
        };
        for nl in [2usize, 4, 6] {
            let kmax = g.k[nk - 1];
            let lags: Vec<f64> = (0..nl).map(|i| 0.1 * (kmax / 0.1f64).powf(i as f64 / (nl.max(2) - 1) as f64)).collect();
            let r = RogerFit::fit(&table, &lags, &s.rfa).unwrap();
            let mut worst: f64 = 0.0;
            let mut tail: f64 = 0.0;
            for &k in &[0.2, 0.3, 0.4, 0.5] {
                let q = s.truth.spline.value(k).view((0, 0), (4, 4)).into_owned();
                worst = worst.max((&q - r.eval(k)).norm() / q.norm());
            }
            for &k in &[1.0, 2.0, 3.0, 5.0] {
                let q = s.truth.spline.value(k).view((0, 0), (4, 4)).into_owned();
                tail = tail.max((&q - r.eval(k)).norm() / q.norm());
            }
            println!("roger narrow={narrow} nl {nl} lags {lags:.3?}: flutter {worst:.4} tail {tail:.4}");
        }
    }
}

#[test]
fn time_diag() {
    use dwt::closed_loop::detect::{bisect, growth_rate, DetectSettings};
    use dwt::closed_loop::time_domain::{TimeLoop, TimeSettings, Velocity};
    let s = paper();
    let sp = spec(4);
    let aero = s.loop_aero(4).unwrap();
    let lin = closed_loop::ideal(&s.truth, &s.candidates, &sp, &aero, SignalPath::delay(0.0)).unwrap();
    let on = lin.onset(100.0, 500.0, 80).unwrap().unwrap();
    let mut tl = TimeLoop::new(&lin, None, 1e-4).unwrap();
    let ds = DetectSettings::default();
    for frac in [0.5, 0.95, 1.0, 1.05] {
        let v = frac * on.velocity_m_s;
        let t0 = std::time::Instant::now();
        let rec = tl.run(Velocity::Constant(v), 60000, &TimeSettings::default());
        let el = t0.elapsed().as_secs_f64();
        let ab = lin.abscissa(v).unwrap();
        println!("V {v:.1}: sigma time {:.4} eigen {:.4} ({el:.3} s)", growth_rate(&rec, &ds), ab.growth_rate_1_s);
    }
    for noise in [0.0, 0.1] {
        let ts = TimeSettings { sensor_noise: noise, ..TimeSettings::default() };
        let t0 = std::time::Instant::now();
        let d = bisect(&mut tl, s.truth.start.velocity_m_s, &ts, &ds).unwrap();
        println!("noise {noise}: bisect {:.3} vs eigen {:.3} ({:+.3} %), {} runs, {:.2} s", d.velocity_m_s, on.velocity_m_s, 100.0 * (d.velocity_m_s / on.velocity_m_s - 1.0), d.runs, t0.elapsed().as_secs_f64());
    }
}

#[test]
fn env_diag() {
    use dwt::closed_loop::detect::envelope;
    use dwt::closed_loop::time_domain::{TimeLoop, TimeSettings, Velocity};
    let s = paper();
    let sp = spec(4);
    let aero = s.loop_aero(4).unwrap();
    let lin = closed_loop::ideal(&s.truth, &s.candidates, &sp, &aero, SignalPath::delay(0.0)).unwrap();
    let mut tl = TimeLoop::new(&lin, None, 1e-4).unwrap();
    for v in [200.0, 240.0, 255.0] {
        let rec = tl.run(Velocity::Constant(v), 60000, &TimeSettings { sensor_noise: 0.1, ..TimeSettings::default() });
        let env = envelope(&rec, 0.25);
        println!("V {v}: rms {:?}", rec.sensor_rms.iter().map(|x| format!("{x:.1e}")).collect::<Vec<_>>());
        println!("  env {:?}", env.iter().map(|p| (p.1 * 100.0).round() / 100.0).collect::<Vec<_>>());
    }
}

#[test]
fn ctl_diag() {
    use dwt::closed_loop::detect::{bisect, DetectSettings};
    use dwt::closed_loop::time_domain::{TimeLoop, TimeSettings, Velocity};
    let s = paper();
    let sp = spec(4);
    let aero = s.loop_aero(4).unwrap();
    let (rig, design) = s.loop_controller(&sp).unwrap();
    let lin = closed_loop::controlled(&s.truth, &s.candidates, &sp, &aero, SignalPath::delay(0.0), &rig, &design.controller).unwrap();
    let on = lin.onset(100.0, 500.0, 80).unwrap().unwrap();
    let mut tl = TimeLoop::new(&lin, Some(&design.discrete), 1e-4).unwrap();
    println!("flops/step {} modal {:?}", tl.flops_per_step(), tl.modal());
    let t0 = std::time::Instant::now();
    let _ = tl.run(Velocity::Constant(200.0), 100000, &TimeSettings::default());
    println!("10 s run: {:.3} s", t0.elapsed().as_secs_f64());
    let d = bisect(&mut tl, s.truth.start.velocity_m_s, &TimeSettings::default(), &DetectSettings::default()).unwrap();
    println!("ctl: bisect {:.3} vs eigen {:.3} ({:+.3} %)", d.velocity_m_s, on.velocity_m_s, 100.0 * (d.velocity_m_s / on.velocity_m_s - 1.0));
}
