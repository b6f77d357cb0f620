//! Physical ranges: values that pass the hard checks (finite, positive) but lie far outside
//! what real hardware has, e.g. a 1e-300 Ω coil, get a warning naming the value and the range.
//! The bounds are generous (decades beyond the paper's Table 1 and common aluminium plates), so
//! a warning means a typo or a wrong unit, not an unusual design.

use super::LoadedCase;
use crate::exciters::ExciterParam;

/// (lowest, highest) that makes sense for an exciter parameter.
fn exciter_range(p: ExciterParam) -> (f64, f64) {
    match p {
        ExciterParam::Mass => (1e-3, 1e3),
        ExciterParam::Damping => (0.0, 1e5),
        ExciterParam::Stiffness => (0.0, 1e8),
        ExciterParam::ForceConstant => (1e-2, 1e3),
        ExciterParam::Resistance => (1e-3, 1e3),
        ExciterParam::Inductance => (1e-7, 1.0),
        ExciterParam::AmplifierGain => (1e-2, 1e3),
    }
}

/// Plate thickness (m): foil to slab.
const THICKNESS_M: (f64, f64) = (1e-5, 1.0);
/// Young's modulus (Pa): soft rubber to diamond.
const YOUNGS_MODULUS_PA: (f64, f64) = (1e6, 1.2e12);
/// Density (kg/m³) of a massive material: foam to osmium (0 is allowed: a massless model part).
const DENSITY_KG_M3: (f64, f64) = (1.0, 2.3e4);
/// Plate dimension (m) of a ground-test article: a coupon to a large lab specimen (the paper's plate is
/// 2.54 m; a full-size wing is modelled by beam lines, not one plate mesh).
const PLATE_SIZE_M: (f64, f64) = (1e-2, 5.0);
/// Densities of the materials a plate is usually named after (kg/m³), and the relative band around
/// them that alloys cover: a named material far outside its band is a typo or a wrong unit (1225 for
/// aluminium is the air's 1.225 in g/L, or a factor of 2.2 off).
const NAMED_DENSITIES: &[(&str, f64)] = &[
    ("alumin", 2700.0),
    ("steel", 7850.0),
    ("titan", 4500.0),
    ("magnes", 1780.0),
    ("copper", 8940.0),
    ("brass", 8500.0),
];
const NAMED_DENSITY_BAND: f64 = 0.15;
/// Modal damping ratio of a built-up structure.
const DAMPING_RATIO: (f64, f64) = (0.0, 0.2);

/// Every warning of the case, one line each, naming where the value came from.
pub fn warnings(lc: &LoadedCase) -> Vec<String> {
    let c = &lc.case;
    let mut out = Vec::new();
    let mut warn = |key: String, v: f64, (lo, hi): (f64, f64), unit: &str, what: &str| {
        // Non-finite or negative values are errors of the stage that reads them, not warnings.
        if v.is_finite() && v >= 0.0 && (v < lo || v > hi) {
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" {unit}")
            };
            let reason = format!(
                "outside {lo:e}..{hi:e}{unit}, the range that makes sense for {what}; check the value and its unit"
            );
            out.push(lc.invalid(&key, super::num(v), reason).to_string());
        }
    };
    fe_warnings(c, &mut warn);
    let d = c.exciter_defaults.params();
    for p in ExciterParam::ALL {
        let unit = if p == ExciterParam::AmplifierGain {
            "V/V"
        } else {
            p.unit()
        };
        warn(
            format!("exciter_defaults.{}", p.field_name()),
            p.get(&d),
            exciter_range(p),
            unit,
            p.description(),
        );
        for (i, e) in c.exciters.iter().enumerate() {
            if let Some(v) = e.override_for(p) {
                warn(
                    format!("exciters[{}].{}", i + 1, p.field_name()),
                    v,
                    exciter_range(p),
                    unit,
                    p.description(),
                );
            }
        }
    }
    if let Some(z) = c.structure.damping_ratio {
        warn(
            "structure.damping_ratio".into(),
            z,
            DAMPING_RATIO,
            "",
            "a structure's damping ratio",
        );
    }
    out
}

/// The `[fe]` section's materials, damping and thicknesses.
fn fe_warnings(c: &super::Case, warn: &mut impl FnMut(String, f64, (f64, f64), &str, &str)) {
    let Some(fe) = &c.fe else { return };
    warn(
        "fe.damping_ratio".into(),
        fe.damping_ratio,
        DAMPING_RATIO,
        "",
        "a structure's damping ratio",
    );
    for (i, z) in fe.damping_ratios.iter().enumerate() {
        warn(
            format!("fe.damping_ratios[{}]", i + 1),
            *z,
            DAMPING_RATIO,
            "",
            "a structure's damping ratio",
        );
    }
    for (i, m) in fe.materials.iter().enumerate() {
        let key = format!("fe.materials[{}]", i + 1);
        warn(
            format!("{key}.youngs_modulus_pa"),
            m.youngs_modulus_pa,
            YOUNGS_MODULUS_PA,
            "Pa",
            "a Young's modulus",
        );
        if m.density_kg_m3 != 0.0 {
            let name = m.name.to_lowercase();
            match NAMED_DENSITIES.iter().find(|(stem, _)| name.contains(stem)) {
                Some(&(_, rho)) => warn(
                    format!("{key}.density_kg_m3"),
                    m.density_kg_m3,
                    (
                        (rho * (1.0 - NAMED_DENSITY_BAND)).round(),
                        (rho * (1.0 + NAMED_DENSITY_BAND)).round(),
                    ),
                    "kg/m3",
                    &format!("a material named \"{}\" (about {rho} kg/m3)", m.name),
                ),
                None => warn(
                    format!("{key}.density_kg_m3"),
                    m.density_kg_m3,
                    DENSITY_KG_M3,
                    "kg/m3",
                    "a solid's density",
                ),
            }
        }
    }
    let sizes = fe.trapezoid_plates.iter().enumerate().flat_map(|(i, p)| {
        let key = format!("fe.trapezoid_plates[{}]", i + 1);
        [
            (format!("{key}.root_chord_m"), p.root_chord_m),
            (format!("{key}.tip_chord_m"), p.tip_chord_m),
            (format!("{key}.span_m"), p.span_m),
        ]
    });
    let sizes = sizes.chain(fe.rectangular_plates.iter().enumerate().flat_map(|(i, p)| {
        let key = format!("fe.rectangular_plates[{}]", i + 1);
        [
            (format!("{key}.length_x_m"), p.length_x_m),
            (format!("{key}.width_y_m"), p.width_y_m),
        ]
    }));
    for (key, v) in sizes {
        // a zero tip chord (a delta) is a valid shape, not a size
        if v > 0.0 {
            warn(key, v, PLATE_SIZE_M, "m", "a plate of a ground-test article");
        }
    }
    let plates = fe
        .trapezoid_plates
        .iter()
        .enumerate()
        .filter_map(|(i, p)| Some((format!("fe.trapezoid_plates[{}]", i + 1), p.thickness_m?)))
        .chain(
            fe.rectangular_plates
                .iter()
                .enumerate()
                .filter_map(|(i, p)| Some((format!("fe.rectangular_plates[{}]", i + 1), p.thickness_m?))),
        )
        .chain(
            fe.shells
                .iter()
                .enumerate()
                .filter_map(|(i, s)| Some((format!("fe.shells[{}]", i + 1), s.thickness_m?))),
        );
    for (key, t) in plates {
        warn(format!("{key}.thickness_m"), t, THICKNESS_M, "m", "a plate's thickness");
    }
}
