//! The paper plate with 4 exciters under its designed controller (Sect. 4.3): tracking in the
//! 5-20 Hz band within 5 % amplitude error and leakage below 5 % with 10 % feedback noise
//! (Fig. 11), and K_f and R as the most sensitive exciter parameters (Fig. 12).

use dwt::control::design::design;
use dwt::control::studies::{sensitivity, tracking};

fn paper_plate() -> (dwt::rig::RigDesign, dwt::control::ControllerDesign) {
    let lc = dwt::case::load("paper-plate", &[]).unwrap();
    let rig = dwt::pipeline::rig_design(&lc).unwrap();
    let d = design(&rig, &dwt::pipeline::control_spec(&lc).unwrap()).unwrap();
    (rig, d)
}

#[test]
fn four_exciters_track_within_five_percent_and_leak_below_five_percent() {
    let (_, d) = paper_plate();
    assert_eq!(d.n_exciters, 4);
    let spec = tracking::TrackingSpec {
        drive_channels: vec![],
        frequencies_hz: vec![5.0, 7.5, 10.0, 12.5, 15.0, 20.0],
        amplitude_n: 10.0,
        noise_level: 0.1,
        seed: 3,
        settle_s: 0.8,
        window_s: 1.0,
    };
    let res = tracking::study(&d.plant, &d.discrete, &spec, || {}).unwrap();
    assert_eq!(res.runs.len(), 24);
    for r in &res.runs {
        assert!(
            r.amplitude_error < 0.05,
            "channel {} at {} Hz: {:?}",
            r.drive_channel + 1,
            r.frequency_hz,
            r
        );
        assert!(
            r.max_leakage < 0.05,
            "channel {} at {} Hz: {:?}",
            r.drive_channel + 1,
            r.frequency_hz,
            r
        );
        assert!(r.phase_error_deg.abs() < 5.0, "{r:?}");
    }
}

#[test]
fn noise_is_seeded() {
    let (_, d) = paper_plate();
    let spec = tracking::TrackingSpec {
        drive_channels: vec![1],
        frequencies_hz: vec![10.0],
        amplitude_n: 10.0,
        noise_level: 0.1,
        seed: 9,
        settle_s: 0.2,
        window_s: 0.3,
    };
    let run = |seed: u64, noise_level: f64| {
        let s = tracking::TrackingSpec {
            seed,
            noise_level,
            ..spec.clone()
        };
        tracking::study(&d.plant, &d.discrete, &s, || {}).unwrap()
    };
    let a = run(9, 0.1);
    // Same seed, same result.
    assert_eq!(a, run(9, 0.1));
    // Another seed changes the noise, hence the result; and the noise does act: zero noise differs.
    let other = run(10, 0.1);
    let quiet = run(9, 0.0);
    assert_ne!(a.runs[0].rms_error, other.runs[0].rms_error);
    assert_ne!(a.runs[0].rms_error, quiet.runs[0].rms_error);
    // 10 % white noise in the feedback raises the RMS tracking error above the noiseless one.
    assert!(a.runs[0].rms_error > quiet.runs[0].rms_error, "{a:?} vs {quiet:?}");
}

#[test]
fn electromagnetic_constant_and_resistance_matter_most() {
    let (rig, d) = paper_plate();
    let spec = sensitivity::SensitivitySpec {
        perturbation: 0.1,
        drive_channel: 0,
        frequency_hz: 10.0,
        amplitude_n: 10.0,
        duration_s: 1.0,
        noise_level: 0.0,
        seed: 1,
    };
    let res = sensitivity::study(&rig, &d.discrete, &spec, || {}).unwrap();
    let order: Vec<&str> = res.parameters.iter().map(|p| p.symbol.as_str()).collect();
    assert!(order[..2].contains(&"K_f") && order[..2].contains(&"R"), "{order:?}");
    // A stronger magnet lowers the error; a larger resistance raises it (both change the plant gain).
    let kf = res.parameters.iter().find(|p| p.symbol == "K_f").unwrap();
    let r = res.parameters.iter().find(|p| p.symbol == "R").unwrap();
    assert!(kf.normalised_slope < 0.0 && r.normalised_slope > 0.0);
}
