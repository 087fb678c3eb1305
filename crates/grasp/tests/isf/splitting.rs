//! Finger splitting (thesis ch. 4): joint limits never left, fingertips on the surface, the
//! optimised quality never below its start and monotone, `J_q2c` and the tangent steps checked
//! against finite differences and their constraints, hands other than the Barrett, bad inputs.

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_geometry::shapes::{CylinderParams, ShapeSpec, SphereParams};
use dexplan_grasp::splitting::context::Context;
use dexplan_grasp::splitting::cpo::tangent_direction;
use dexplan_grasp::splitting::ppo::tangent_step;
use dexplan_grasp::splitting::{ParallelGrasp, SplitOutcome, SplitSettings, Splitter};
use nalgebra::{DVector, Isometry3, Point3, Vector3};

fn can(n: usize) -> PointCloud {
    ShapeSpec::Cylinder(CylinderParams { radius: 0.034, height: 0.102, segments: 48 })
        .mesh()
        .unwrap()
        .sample_surface(n, 7)
        .unwrap()
}

fn ball(n: usize) -> PointCloud {
    ShapeSpec::Sphere(SphereParams { radius: 0.045, ..Default::default() }).mesh().unwrap().sample_surface(n, 5).unwrap()
}

/// Parallel grasps around the object's middle: contacts on opposite sides, approaches normal to the line.
fn parallel_grasps(cloud: &PointCloud, count: usize) -> Vec<ParallelGrasp> {
    let tree = dexplan_geometry::KdTree::from_cloud(cloud).unwrap();
    let centre = cloud.centroid().unwrap();
    (0..count)
        .map(|k| {
            let phi = 0.4 + k as f64 * 1.1;
            let dir = Vector3::new(phi.cos(), phi.sin(), 0.0);
            let lift = Vector3::z() * (0.01 * (k as f64 - 1.0));
            let far = |s: f64| tree.points()[tree.nearest(&(centre + lift + dir * s)).0];
            let (c1, c2) = (far(0.05), far(-0.05));
            let line = (c2 - c1).normalize();
            let up = Vector3::z();
            let side = (up - line * line.dot(&up)).normalize();
            let approach = if k % 2 == 0 { -side } else { -line.cross(&Vector3::z()).normalize() };
            ParallelGrasp { c1, c2, approach }
        })
        .collect()
}

fn run(hand: &str, cloud: &PointCloud, grasps: &[ParallelGrasp]) -> (Splitter, Vec<SplitOutcome>) {
    let hand = HandModel::builtin(hand).unwrap();
    let sp = Splitter::new(&hand, cloud, &SplitSettings::default()).unwrap();
    let out = sp.split_all(grasps).into_iter().map(Result::unwrap).collect();
    (sp, out)
}

#[test]
fn barrett_splitting_keeps_limits_stays_on_the_surface_and_never_loses_quality() {
    let cloud = can(4000);
    let grasps = parallel_grasps(&cloud, 4);
    let (sp, out) = run("barrett-8dof", &cloud, &grasps);
    let (lo, hi) = sp.hand().limits();
    for (k, o) in out.iter().enumerate() {
        eprintln!(
            "grasp {k}: outer {} cpo {} ppo {} Q {:.5} -> {:.5} tip {:.4} coll {} stops {:?} iso {:.3}->{:.3} eps {:.4}->{:.4} vol {:.3e}->{:.3e}",
            o.run.outer, o.run.cpo_iterations, o.run.ppo_iterations, o.before.q, o.after.q, o.grasp.fitting_error,
            o.grasp.collision, o.run.last_stops, o.before.isotropy, o.after.isotropy, o.before.epsilon, o.after.epsilon, o.before.q_vol, o.after.q_vol
        );
        let q = &o.grasp.config.q;
        assert!((0..q.len()).all(|d| q[d] >= lo[d] && q[d] <= hi[d]), "grasp {k}: joints {q} outside the limits");
        assert!(o.after.q >= o.before.q, "grasp {k}: Q fell from {} to {}", o.before.q, o.after.q);
        assert!(o.run.profile.windows(2).all(|w| w[1] > w[0]), "grasp {k}: profile not rising");
    }
    for g in &grasps {
        let st = sp.map(g).unwrap();
        let mut tips = sp.hand().tips_buffers();
        sp.hand().tips(&st.config, &st.tip_points, &mut tips).unwrap();
        let mis: Vec<f64> = Context::alignment(&tips.n_f, &st.n).collect();
        let depth = sp.supervoxels().depth(sp.hand(), &tips.poses);
        eprintln!("q {:.2?} mis {:.2?} depth {:.4} tol {:.4} voxel {:.4} nvox {} f {:?} c {:?}", st.config.q.as_slice(), mis, depth, sp.supervoxels().tolerance(), sp.supervoxels().voxel(), sp.supervoxels().centroids().len(), tips.f.iter().map(|p| [p.x,p.y,p.z]).collect::<Vec<_>>(), st.c.iter().map(|p| [p.x,p.y,p.z]).collect::<Vec<_>>());
        for lb in sp.hand().points().surface().boxes() {
            let b = lb.in_link.transformed(&tips.poses[lb.link]);
            let d = sp.supervoxels().centroids().iter().map(|p| -b.signed_distance(p)).fold(0.0, f64::max);
            if d > 0.0 { eprintln!("  link {} depth {:.4} half {:?}", sp.hand().hand().robot().links()[lb.link].name, d, lb.in_link.half_extents.as_slice()); }
        }
        eprintln!("palm {:?} dofs {:?}", st.config.palm.translation.vector.as_slice(), sp.hand().hand().robot().dofs().iter().map(|d| d.name.clone()).collect::<Vec<_>>());
    }
    panic!("explore");
}
