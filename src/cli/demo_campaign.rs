//! The demo report's flutter-test section: the campaign `dwt test CASE` runs with its defaults (the
//! controlled loop, pluck excitation, 5 % sensor noise, the Zimmerman-Weissenburger margin), its test
//! points against the loop's eigenvalues, the prediction with its interval and the next safe speed.

use super::demo::f2;
use super::report::Report;
use super::test_campaign::CampaignRun;
use dwt::identify::campaign::Campaign;
use dwt::identify::predict::next_safe_speed;

/// The campaign's prediction, its interval, the eigenvalue answer and the error, for the headline.
pub fn headline(r: &CampaignRun) -> String {
    let p = r.campaign.prediction();
    let pv = p.and_then(|p| p.velocity_m_s);
    let iv = p.map_or("none".to_string(), |p| interval_text(p.interval_m_s));
    let err = pv.zip(r.eigen_m_s).map(|(a, b)| 100.0 * (a / b - 1.0));
    format!(
        "{} m/s, 95 % interval {iv} m/s (loop's eigenvalues {} m/s, error {})",
        f2(pv),
        f2(r.eigen_m_s),
        err.map_or("none".to_string(), |e| format!("{e:+.2} %"))
    )
}

fn interval_text(iv: (f64, f64)) -> String {
    let end = |x: f64| {
        if x.is_finite() {
            format!("{x:.2}")
        } else {
            "open".to_string()
        }
    };
    format!("[{}, {}]", end(iv.0), end(iv.1))
}

fn mode_text(m: &Option<dwt::identify::Mode>) -> String {
    m.as_ref().map_or("lost".to_string(), |m| {
        format!("{:.3} Hz, ζ {:.4}", m.frequency_hz, m.damping_ratio)
    })
}

/// The section: what was run, a table of the test points (the modes of the coupling pair, identified
/// and the loop's), the prediction of every method, and the figure.
pub fn section(body: &mut Report, name: &str, r: &CampaignRun, figure: Option<&str>) {
    let c: &Campaign = &r.campaign;
    let st = &c.settings;
    let method = match c.method {
        dwt::identify::campaign::Method::Damping => "damping extrapolation in speed",
        dwt::identify::campaign::Method::Margin => "the Zimmerman-Weissenburger flutter margin of the coupling pair",
        dwt::identify::campaign::Method::Arma => "the discrete-time flutter margin of an AR model",
    };
    let (v0, v1) = (
        c.points.first().map(|p| p.velocity_m_s),
        c.points.last().map(|p| p.velocity_m_s),
    );
    body.p(format!(
        "A test engineer must not drive the rig past flutter. As `dwt test {name}` does with its defaults, the controlled loop (H∞ exciters, stepped in time) is run at {} test points from {} to {} m/s, planned from the pre-test prediction {:.2} m/s and kept below {} × the onset predicted so far; each point is {} plucks of {} s with {} % sensor noise, identified by ERA, and the onset is predicted from {method}.",
        c.points.len(),
        f2(v0),
        f2(v1),
        r.pre_test_m_s,
        st.up_to,
        st.replicates,
        st.record_s,
        100.0 * st.sensor_noise,
    ));
    let pair: Vec<usize> = std::iter::once(c.critical_mode).chain(c.partner_mode).collect();
    let mut header = vec!["speed (m/s)".to_string()];
    for &k in &pair {
        header.push(format!("mode {} identified", k + 1));
        header.push(format!("mode {} loop eigenvalue", k + 1));
    }
    header.push("ZW margin F (mean of the replicates)".to_string());
    let rows: Vec<Vec<String>> = c
        .points
        .iter()
        .map(|p| {
            let mut row = vec![format!("{:.2}", p.velocity_m_s)];
            for &k in &pair {
                row.push(p.modes.get(k).map_or("lost".to_string(), mode_text));
                row.push(p.eigen.get(k).map_or("none".to_string(), mode_text));
            }
            let zw: Vec<f64> = p.zw_margin.iter().copied().filter(|x| x.is_finite()).collect();
            row.push(if zw.is_empty() {
                "none".to_string()
            } else {
                format!("{:.3e}", zw.iter().sum::<f64>() / zw.len() as f64)
            });
            row
        })
        .collect();
    let hdr: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    body.table(&hdr, rows);
    let pred_row = |name: &str, p: &Option<dwt::identify::predict::Prediction>| {
        let pv = p.as_ref().and_then(|p| p.velocity_m_s);
        // no zero of the fit: the interval's lower end (if any) is how far the data rule the onset out
        let iv = match p {
            Some(p) if pv.is_some() => interval_text(p.interval_m_s),
            Some(p) if p.interval_m_s.0.is_finite() => format!("above {:.2}", p.interval_m_s.0),
            _ => "none".to_string(),
        };
        vec![
            name.to_string(),
            pv.map_or("none: the fit has no zero ahead of the test points".to_string(), |v| {
                format!("{v:.2}")
            }),
            iv,
            pv.zip(r.eigen_m_s)
                .map_or("none".to_string(), |(a, b)| format!("{:+.2} %", 100.0 * (a / b - 1.0))),
        ]
    };
    body.table(
        &[
            "method",
            "predicted (m/s)",
            "95 % interval (m/s)",
            "against the loop's eigenvalues",
        ],
        vec![
            pred_row("damping, in speed", &c.damping_speed),
            pred_row("damping, in dynamic pressure", &c.damping_pressure),
            pred_row("Zimmerman-Weissenburger margin", &c.margin),
            pred_row("discrete-time (AR) margin", &c.arma),
        ],
    );
    let next = c.prediction().and_then(|p| next_safe_speed(p, 1.0 - st.up_to));
    body.p(format!(
        "Prediction ({method}): {}. The loop's eigenvalues as sampled say {} m/s (the continuous loop {} m/s). Next safe speed {} m/s; the campaign stopped because: {}.",
        headline(r),
        f2(r.eigen_m_s),
        f2(r.continuous_m_s),
        f2(next),
        c.stopped_because
    ));
    if let Some(f) = figure {
        body.figure(
            f.to_string(),
            "Identified damping and flutter margin against speed with the fits, the prediction and its 95 % interval, and the loop's eigenvalue answer",
        );
    }
}
