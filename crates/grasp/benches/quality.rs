//! Criterion benches of the grasp-quality metrics (targets: epsilon for 4 contacts
//! x 8 cone edges <= 0.3 ms; Q_gsp of a typical grasp <= 50 us; the L-infinity epsilon, optional).
//! `--features qhull` adds Qhull on the same wrench set.
use criterion::{Criterion, criterion_group, criterion_main};
use dexplan_grasp::quality::hull::is_full_dimensional;
use dexplan_grasp::quality::{
    Contact, ContactModel, GraspMap, QualityScratch, WrenchSettings, ferrari_canny_epsilon,
    ferrari_canny_epsilon_inf_with, gsp_quality, is_force_closure, is_force_closure_exact,
    is_force_closure_lp,
};
use dexplan_grasp::quality::{Hull6, primitive_wrenches};
use nalgebra::{Point3, Vector3};
use std::hint::black_box;

fn sphere_contacts(dirs: &[[f64; 3]], model: ContactModel) -> Vec<Contact> {
    dirs.iter()
        .map(|d| {
            let p = Vector3::new(d[0], d[1], d[2]).normalize() * 0.05;
            Contact::new(Point3::from(p), -p, model).unwrap()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let settings = WrenchSettings { torque_scale: 0.05, ..Default::default() };
    let four = sphere_contacts(
        &[[1.0, 0.1, 0.2], [-0.9, 0.3, -0.1], [0.1, -1.0, 0.4], [-0.2, 0.8, 0.9]],
        ContactModel::PointWithFriction { mu: 0.5 },
    );
    let three_soft = sphere_contacts(
        &[[1.0, 0.0, 0.1], [-0.5, 0.87, -0.1], [-0.5, -0.87, 0.05]],
        ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.005 },
    );
    let mut w = Vec::new();
    primitive_wrenches(&four, &settings, &mut w).unwrap();
    let mut ws = Hull6::new();
    eprintln!("4x8: {:?}, {} facets, depth {:e}", ws.build(&w), ws.num_facets(), -ws.max_offset());
    assert!(is_force_closure(&four, &settings).unwrap(), "the 4x8 bench grasp is in force closure");
    c.bench_function("hull6_build_4x8", |b| b.iter(|| ws.build(black_box(&w))));
    c.bench_function("hull6_depth_4x8", |b| b.iter(|| ws.build_depth_only(black_box(&w))));
    #[cfg(feature = "qhull")]
    c.bench_function("qhull_4x8", |b| b.iter(|| dexplan_grasp::quality::WrenchHull::qhull(black_box(&w))));
    c.bench_function("full_dim_4x8", |b| b.iter(|| is_full_dimensional(black_box(&w))));
    c.bench_function("epsilon_4x8", |b| {
        b.iter(|| ferrari_canny_epsilon(black_box(&four), &settings).unwrap())
    });
    let mut scratch = QualityScratch::new();
    let linf = ferrari_canny_epsilon_inf_with(&four, &settings, &mut scratch).unwrap();
    eprintln!("4x8: epsilon L1 {:e}, L-inf {linf:e}", ferrari_canny_epsilon(&four, &settings).unwrap());
    c.bench_function("epsilon_inf_4x8", |b| {
        b.iter(|| ferrari_canny_epsilon_inf_with(black_box(&four), &settings, &mut scratch).unwrap())
    });
    // The explicit Minkowski sum (9^4 = 6561 points), depth-only hull: what the EPA avoids.
    let mut sums = vec![[0.0f64; 6]];
    for contact in w.chunks(8) {
        sums = sums
            .iter()
            .flat_map(|s| {
                std::iter::once(*s).chain(contact.iter().map(|c| std::array::from_fn(|k| s[k] + c[k])))
            })
            .collect();
    }
    c.bench_function("explicit_linf_depth_4x8", |b| b.iter(|| ws.build_depth_only(black_box(&sums))));
    c.bench_function("gsp_3_soft_x8", |b| b.iter(|| gsp_quality(black_box(&three_soft), &settings).unwrap()));
    // A parallel-jaw grasp: two soft pads, slightly off-axis (the contacts ISF grasps extract to).
    let two_soft = sphere_contacts(
        &[[1.0, 0.05, 0.1], [-1.0, 0.02, -0.05]],
        ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.005 },
    );
    assert!(gsp_quality(&two_soft, &settings).unwrap().q_in, "the two-pad bench grasp is in force closure");
    c.bench_function("gsp_2_soft_x8", |b| b.iter(|| gsp_quality(black_box(&two_soft), &settings).unwrap()));
    let s4 = WrenchSettings { cone_edges: 4, ..settings };
    c.bench_function("gsp_3_soft_x4", |b| b.iter(|| gsp_quality(black_box(&three_soft), &s4).unwrap()));
    c.bench_function("force_closure_hull_4x8", |b| {
        b.iter(|| is_force_closure(black_box(&four), &settings).unwrap())
    });
    c.bench_function("force_closure_lp_4x8", |b| {
        b.iter(|| is_force_closure_lp(black_box(&four), &settings).unwrap())
    });
    assert!(is_force_closure_exact(&four, &settings).unwrap(), "exact cones close the 4-contact grasp");
    c.bench_function("force_closure_exact_4", |b| {
        b.iter(|| is_force_closure_exact(black_box(&four), &settings).unwrap())
    });
    c.bench_function("force_closure_exact_3_soft", |b| {
        b.iter(|| is_force_closure_exact(black_box(&three_soft), &settings).unwrap())
    });
    c.bench_function("grasp_map_qvol_iso_4", |b| {
        b.iter(|| {
            let g = GraspMap::new(black_box(&four), &settings).unwrap();
            (g.q_vol(), g.isotropy())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
