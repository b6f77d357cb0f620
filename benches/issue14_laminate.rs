//! Element stiffness with a laminate (issue 14 target: no more than twice the isotropic element):
//! one MITC4 element's K and M, isotropic aluminium against an unsymmetric three-ply CFRP laminate
//! with its material axis at 30° (the laminate path adds the axis rotation of A, B, D and A_s and
//! the mass moment; both paths integrate the same 6 × 6 [A B; B D]).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use dwt::structure::fe::elements::mitc4;
use dwt::structure::fe::elements::shell::ShellSection;
use dwt::structure::fe::laminate::{Laminate, OrthotropicMaterial, Ply};
use dwt::structure::fe::material::Material;
use nalgebra::Vector3;

fn element(c: &mut Criterion) {
    let p = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.1, 0.01, 0.0),
        Vector3::new(0.12, 0.09, 0.0),
        Vector3::new(-0.01, 0.08, 0.0),
    ];
    let iso = ShellSection::new(&Material::aluminium(), 2e-3);
    let cfrp = OrthotropicMaterial {
        name: "cfrp".into(),
        e1_pa: 140e9,
        e2_pa: 10e9,
        nu12: 0.3,
        g12_pa: 5e9,
        g13_pa: 5e9,
        g23_pa: 3.5e9,
        density_kg_m3: 1600.0,
    };
    let lam = Laminate {
        name: "l".into(),
        plies: [0.0, 45.0, 90.0]
            .iter()
            .map(|&a| Ply {
                material: cfrp.clone(),
                thickness_m: 0.3e-3,
                angle_deg: a,
            })
            .collect(),
    };
    let lam_sec = ShellSection::laminate(&lam, 0.9e-3, [1.0, 0.0, 0.0], 30.0);
    let mut g = c.benchmark_group("mitc4_element");
    g.bench_function("isotropic", |b| {
        b.iter(|| black_box(mitc4::matrices(&p, &iso, "e").unwrap()))
    });
    g.bench_function("laminate_unsymmetric_30deg", |b| {
        b.iter(|| black_box(mitc4::matrices(&p, &lam_sec, "e").unwrap()))
    });
    // the section itself (CLT over the plies), once per element in assembly
    g.bench_function("laminate_section_clt", |b| {
        b.iter(|| black_box(ShellSection::laminate(&lam, 0.9e-3, [1.0, 0.0, 0.0], 30.0)))
    });
    g.finish();
}

criterion_group!(benches, element);
criterion_main!(benches);
