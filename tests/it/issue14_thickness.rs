//! Issue 14, thickness distributions of the plate generators: a table over chord fraction × span
//! fraction (t/c times the local chord, or metres) or one thickness per element from a CSV.
//!
//! - The mass of a tapered, swept plate with a NACA 0012 thickness distribution equals the
//!   closed form ∫ ρ t dA = ρ s ∫₀¹ (t/c)(ξ) dξ · (c_r² + c_r c_t + c_t²)/3 (the table is piecewise
//!   linear, so ∫ (t/c) dξ is its trapezoid sum): to round-off on a mesh whose chord lines hold the
//!   table's breakpoints (the element quadrature is exact there), to the kinks' O(h²) otherwise.
//! - A cantilever strip whose thickness tapers linearly (root 10 mm, tip 5 mm) has the bending
//!   frequencies of the tapered Euler-Bernoulli beam, computed here by Rayleigh-Ritz (polynomial
//!   basis, itself checked against the uniform beam's 1.87510², 4.69409², 7.85476²).

use dwt::structure::fe::case_section::FeSection;
use dwt::structure::fe::modal::{modal_analysis, ModalSettings};
use dwt::structure::fe::FeModel;
use nalgebra::DMatrix;

const RHO: f64 = 2700.0;

fn fe(text: &str) -> FeSection {
    toml::from_str(text).unwrap()
}

fn model(text: &str) -> FeModel {
    fe(text).build("t", 4).unwrap().model
}

/// NACA 4-digit thickness t/c = 5 τ (0.2969 √x − 0.1260 x − 0.3516 x² + 0.2843 x³ − 0.1015 x⁴).
fn naca_t_over_c(tau: f64, x: f64) -> f64 {
    5.0 * tau * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3) - 0.1015 * x.powi(4))
}

fn airfoil_plate(elements_chordwise: usize, triangles: bool) -> (String, f64) {
    let xs: Vec<f64> = (0..=20).map(|i| i as f64 / 20.0).collect();
    let tc: Vec<f64> = xs.iter().map(|&x| naca_t_over_c(0.12, x)).collect();
    let fmt = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", ");
    let text = format!(
        r#"
[[materials]]
name = "al"
youngs_modulus_pa = 71e9
poisson_ratio = 0.33
density_kg_m3 = {RHO}

[[trapezoid_plates]]
root_chord_m = 1.2
tip_chord_m = 0.5
span_m = 2.0
le_sweep_deg = 20.0
material = "al"
elements_chordwise = {elements_chordwise}
elements_spanwise = 7
triangles = {triangles}

[trapezoid_plates.thickness_table]
chord_fractions = [{}]
span_fractions = [0.5]
thickness_to_chord = [[{}]]

[[constraints]]
y_m = 0.0
components = "123456"
"#,
        fmt(&xs),
        fmt(&tc)
    );
    // ∫ (t/c) dξ of the piecewise-linear table: the trapezoid sum
    let int_tc: f64 = tc.windows(2).map(|w| 0.5 * (w[0] + w[1]) / 20.0).sum();
    let (cr, ct, s) = (1.2, 0.5, 2.0);
    (text, RHO * s * int_tc * (cr * cr + cr * ct + ct * ct) / 3.0)
}

#[test]
fn airfoil_thickness_plate_mass_is_the_integral_of_rho_t() {
    for triangles in [false, true] {
        let (text, exact) = airfoil_plate(20, triangles);
        let m = model(&text).mass_kg().unwrap();
        assert!(
            (m / exact - 1.0).abs() < 1e-12,
            "aligned, triangles {triangles}: {m} vs {exact}"
        );
    }
    // chord lines off the breakpoints: the kinks inside elements cost O(h²)
    let errs: Vec<f64> = [7, 14, 28]
        .iter()
        .map(|&n| {
            let (text, exact) = airfoil_plate(n, false);
            (model(&text).mass_kg().unwrap() / exact - 1.0).abs()
        })
        .collect();
    println!("mass error with chord lines off the breakpoints (7, 14, 28 chordwise): {errs:?}");
    assert!(errs[0] < 2e-3 && errs[2] < errs[0], "{errs:?}");
    // thicker at mid-chord than near the edges, scaled by the local chord
    let m = model(&airfoil_plate(20, false).0);
    let (root_mid, tip_mid) = (&m.shells[6], &m.shells[6 + 20 * 6]);
    // a strip's area-weighted chord: ∫c² dη / ∫c dη = (2/3)(c0² + c0 c1 + c1²)/(c0 + c1)
    let c = |j: f64| 1.2 - 0.7 * j / 7.0;
    let cbar = |j: f64| (2.0 / 3.0) * (c(j).powi(2) + c(j) * c(j + 1.0) + c(j + 1.0).powi(2)) / (c(j) + c(j + 1.0));
    let ratio = root_mid.thickness_m / tip_mid.thickness_m;
    assert!((ratio / (cbar(0.0) / cbar(6.0)) - 1.0).abs() < 1e-12, "{ratio}");
    assert!(m.shells[0].thickness_m < 0.5 * root_mid.thickness_m);
}

/// Rayleigh-Ritz for a cantilever of bending stiffness EI(y) and mass per length m(y), basis
/// (y/L)^(n+1), n = 1..=N: the lowest ω (rad/s).
fn rayleigh_ritz(length: f64, ei: &dyn Fn(f64) -> f64, m: &dyn Fn(f64) -> f64, n_terms: usize) -> Vec<f64> {
    // composite 3-point Gauss, exact for polynomials of degree 5 per panel
    let g = [
        (-0.774_596_669_241_483_4, 5.0 / 9.0),
        (0.0, 8.0 / 9.0),
        (0.774_596_669_241_483_4, 5.0 / 9.0),
    ];
    let panels = 400;
    let mut k = DMatrix::<f64>::zeros(n_terms, n_terms);
    let mut mm = DMatrix::<f64>::zeros(n_terms, n_terms);
    for p in 0..panels {
        let (a, b) = (p as f64 / panels as f64, (p + 1) as f64 / panels as f64);
        for (x, w) in g {
            let u = 0.5 * (a + b) + 0.5 * (b - a) * x;
            let wy = w * 0.5 * (b - a) * length;
            let y = u * length;
            // φ_n = u^(n+1), φ_n'' = (n+1) n u^(n−1) / L²
            let phi: Vec<f64> = (1..=n_terms).map(|n| u.powi(n as i32 + 1)).collect();
            let dd: Vec<f64> = (1..=n_terms)
                .map(|n| ((n + 1) * n) as f64 * u.powi(n as i32 - 1) / (length * length))
                .collect();
            for i in 0..n_terms {
                for j in 0..n_terms {
                    k[(i, j)] += wy * ei(y) * dd[i] * dd[j];
                    mm[(i, j)] += wy * m(y) * phi[i] * phi[j];
                }
            }
        }
    }
    let l = mm.cholesky().unwrap().l();
    let li = l.try_inverse().unwrap();
    let a = &li * k * li.transpose();
    let mut w: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().map(|l| l.sqrt()).collect();
    w.sort_by(|a, b| a.total_cmp(b));
    w
}

#[test]
fn rayleigh_ritz_reference_gives_the_uniform_beam() {
    let w = rayleigh_ritz(1.0, &|_| 1.0, &|_| 1.0, 9);
    for (got, beta) in w.iter().zip([1.875_104_07, 4.694_091_13, 7.854_757_44]) {
        assert!((got / (beta * beta) - 1.0).abs() < 1e-5, "{got} vs {}", beta * beta);
    }
}

#[test]
fn linearly_tapered_cantilever_strip_matches_the_tapered_beam() {
    let (b, l, t0, t1, e) = (0.05, 1.0, 0.010, 0.005, 70e9);
    let text = format!(
        r#"
[[materials]]
name = "m"
youngs_modulus_pa = {e}
poisson_ratio = 0.0
density_kg_m3 = {RHO}

[[rectangular_plates]]
length_x_m = {b}
width_y_m = {l}
material = "m"
elements_x = 2
elements_y = 80

[rectangular_plates.thickness_table]
chord_fractions = [0.5]
span_fractions = [0.0, 1.0]
thickness_m = [[{t0}], [{t1}]]

[[constraints]]
y_m = 0.0
components = "123456"

# in-plane motion out of the way: only bending and torsion remain
[[constraints]]
node_range = [1, 1000]
components = "126"
"#
    );
    let m = model(&text);
    let fe = modal_analysis(
        &m,
        &ModalSettings {
            n_modes: 3,
            ..Default::default()
        },
    )
    .unwrap();
    let t = |y: f64| t0 + (t1 - t0) * y / l;
    let rr = rayleigh_ritz(l, &|y| e * b * t(y).powi(3) / 12.0, &|y| RHO * b * t(y), 9);
    for (i, (w2, w_ref)) in fe.omega2.iter().zip(&rr).enumerate() {
        let w = w2.sqrt();
        println!(
            "mode {}: FE {w:.4} rad/s, Rayleigh-Ritz {w_ref:.4} rad/s ({:+.4} %)",
            i + 1,
            100.0 * (w / w_ref - 1.0)
        );
        assert!(
            (w / w_ref - 1.0).abs() < 1e-3,
            "mode {}: FE {w} vs Rayleigh-Ritz {w_ref} rad/s",
            i + 1
        );
    }
    // and the taper matters: the uniform 10 mm strip is well away from it
    let uniform = 1.875_104_07f64.powi(2) / (l * l) * (e * t0 * t0 / (12.0 * RHO)).sqrt();
    assert!((fe.omega2[0].sqrt() / uniform - 1.0).abs() > 0.05);
}

fn csv_plate(csv: &str) -> String {
    format!(
        r#"
[[materials]]
name = "al"
youngs_modulus_pa = 71e9
poisson_ratio = 0.33
density_kg_m3 = {RHO}

[[rectangular_plates]]
length_x_m = 0.4
width_y_m = 0.6
material = "al"
elements_x = 2
elements_y = 3
first_element_id = 11
thickness_csv = "{csv}"
"#
    )
}

#[test]
fn per_element_thickness_from_a_csv() {
    let dir = tempfile::tempdir().unwrap();
    let rows: String = (11..17).map(|id| format!("{id}, {}\n", 0.001 * id as f64)).collect();
    std::fs::write(dir.path().join("t.csv"), format!("element_id,thickness_m\n{rows}")).unwrap();
    // relative to the case file's folder
    let m = fe(&csv_plate("t.csv"))
        .build_in("t", 4, Some(dir.path()))
        .unwrap()
        .model;
    for s in &m.shells {
        assert!((s.thickness_m - 0.001 * s.id as f64).abs() < 1e-15, "{s:?}");
    }
    let area = 0.4 * 0.6 / 6.0;
    let expect: f64 = (11..17).map(|id| RHO * 0.001 * id as f64 * area).sum();
    assert!((m.mass_kg().unwrap() / expect - 1.0).abs() < 1e-12);

    // every failure names the key, and the file line or the element
    let bad = |body: &str| {
        std::fs::write(dir.path().join("b.csv"), body).unwrap();
        fe(&csv_plate("b.csv"))
            .build_in("t", 4, Some(dir.path()))
            .unwrap_err()
            .to_string()
    };
    let e = bad(&rows.replace("13, 0.013", "13, -1"));
    assert!(
        e.starts_with("fe.rectangular_plates[1].thickness_csv = ") && e.contains("b.csv:3"),
        "{e}"
    );
    let e = bad(&rows.replace("14, 0.014\n", ""));
    assert!(
        e.contains("thickness_csv = element 14: the file gives no thickness"),
        "{e}"
    );
    let e = bad(&format!("{rows}99, 0.01\n"));
    assert!(
        e.contains("thickness_csv = element 99: not an element of this plate (its ids are 11..=16)"),
        "{e}"
    );
    let e = bad(&format!("{rows}12, 0.01\n"));
    assert!(e.contains("element 12 is given twice"), "{e}");
    let e = fe(&csv_plate("none.csv"))
        .build_in("t", 4, Some(dir.path()))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("thickness_csv = ") && e.contains("none.csv") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn one_thickness_key_per_plate() {
    let base = csv_plate("t.csv").replace("thickness_csv = \"t.csv\"", "");
    let e = fe(&base).build("t", 4).unwrap_err().to_string();
    assert!(e.starts_with("fe.rectangular_plates[1].thickness_m = (none)"), "{e}");
    let e = fe(&format!("{base}thickness_m = 0.01\nthickness_csv = \"t.csv\"\n"))
        .build("t", 4)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("fe.rectangular_plates[1].thickness_m = 0.01: give one of"),
        "{e}"
    );
    // a single span fraction and a zero at the trailing edge are fine (elements average > 0) ...
    let ok = fe(&format!(
        "{base}[rectangular_plates.thickness_table]\nchord_fractions = [0.0, 1.0]\nspan_fractions = [0.0]\nthickness_m = [[0.01, 0.0]]\n"
    ))
    .build("t", 4)
    .unwrap();
    assert!((ok.model.shells[1].thickness_m - 0.0025).abs() < 1e-15);
    // ... an element of zero mean thickness is not
    let e = fe(&format!(
        "{base}[rectangular_plates.thickness_table]\nchord_fractions = [0.0, 1.0]\nspan_fractions = [0.0]\nthickness_m = [[0.0, 0.0]]\n"
    ))
    .build("t", 4)
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("fe.rectangular_plates[1].thickness_table = element 11: 0"),
        "{e}"
    );
}
