//! `Map` of Alg. 6 (thesis ch. 4, line 2): a parallel grasp `{c_1, c_2, v_ap}` to a start
//! `{c, q, R, t}` of the multi-fingered hand, derived from the hand's kinematics.
//!
//! The fingers are split into two opposing groups by the side of their tips (palm frame, in the
//! plane normal to the approach axis) along the bases' principal axis, as the thesis's "fingers
//! separated into two groups around contacts". The palm is turned so that its approach axis is
//! `v_ap` and the axis from one group to the other is `c_2 - c_1`; each group's fingertips target
//! its contact, spread laterally as their tips are, projected onto the cloud. Palm translation
//! and joints then follow by damped Gauss-Newton inverse kinematics (joints clamped to their
//! limits) on the fingertip positions and, weighted by the pad size, on the fingertip normals
//! against the inward surface normals (so the pads, not their edges, face the object), then on
//! the positions alone to seat the fingertips; the contacts are the nearest cloud points of the fingertips. Both assignments of
//! the groups to `(c_1, c_2)` are tried; the closer fit wins.

use dexplan_geometry::robot::HandConfig;
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector2, Vector3,
};

use crate::error::{GraspError, Result};
use crate::splitting::context::{Context, SplitState};
use crate::splitting::fingers::{SplitHand, Tips, damped_solve};

/// A parallel grasp: two contacts and the approach direction (world).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallelGrasp {
    /// First contact.
    pub c1: Point3<f64>,
    /// Second contact.
    pub c2: Point3<f64>,
    /// Approach direction `v_ap` (unit, from the palm towards the object).
    pub approach: Vector3<f64>,
}

impl ParallelGrasp {
    /// Checks finiteness and that the contacts differ and the approach is not along them.
    pub fn validate(&self) -> Result<()> {
        let finite = self.c1.iter().chain(self.c2.iter()).chain(self.approach.iter()).all(|v| v.is_finite());
        if !finite {
            return Err(GraspError::invalid("parallel grasp: contacts and approach must be finite"));
        }
        let d = self.c2 - self.c1;
        if d.norm() < 1e-6 || self.approach.norm() < 1e-9 {
            return Err(GraspError::invalid("parallel grasp: the contacts coincide or the approach is zero"));
        }
        if d.normalize().cross(&self.approach.normalize()).norm() < 1e-3 {
            return Err(GraspError::invalid("parallel grasp: the approach is along the contact line"));
        }
        Ok(())
    }
}

/// The two finger groups of a hand and the palm-frame geometry of their bases.
#[derive(Debug, Clone)]
pub struct FingerGroups {
    /// Fingers of each group (hand finger order).
    pub groups: [Vec<usize>; 2],
    /// Unit palm-frame axis from group 0's bases to group 1's (normal to the approach).
    pub across: Vector3<f64>,
    /// Lateral palm-frame offset of every finger's base from its group's mean (normal to the
    /// approach and to `across`).
    pub lateral: Vec<f64>,
}

impl FingerGroups {
    /// Groups the fingers of `hand` by the side of their tips at the hand's initial configuration
    /// (the bases of a spread finger can sit on the other side of the palm from where it closes).
    pub fn of(hand: &SplitHand) -> Result<Self> {
        let h = hand.hand();
        let config = h.initial_config(Isometry3::identity());
        let mut poses = vec![Isometry3::identity(); h.robot().num_links()];
        h.link_poses(&config, &mut poses)?;
        let a = h.approach_axis().into_inner();
        let u = if a.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let e1 = a.cross(&u).normalize();
        let e2 = a.cross(&e1);
        let bases: Vec<Vector2<f64>> = h
            .fingers()
            .iter()
            .map(|f| {
                let p = poses[f.tip].translation.vector;
                Vector2::new(p.dot(&e1), p.dot(&e2))
            })
            .collect();
        let n = bases.len() as f64;
        let mean = bases.iter().sum::<Vector2<f64>>() / n;
        let cov =
            bases.iter().fold(nalgebra::Matrix2::zeros(), |c, b| c + (b - mean) * (b - mean).transpose());
        let eig = cov.symmetric_eigen();
        let k = if eig.eigenvalues[0] >= eig.eigenvalues[1] { 0 } else { 1 };
        let axis = eig.eigenvectors.column(k).into_owned();
        let mut groups = [Vec::new(), Vec::new()];
        for (i, b) in bases.iter().enumerate() {
            groups[usize::from((b - mean).dot(&axis) >= 0.0)].push(i);
        }
        if groups.iter().any(Vec::is_empty) {
            return Err(GraspError::invalid(format!(
                "hand '{}': the finger bases do not form two opposing groups",
                h.name()
            )));
        }
        let centroid = |g: &[usize]| g.iter().map(|&i| bases[i]).sum::<Vector2<f64>>() / g.len() as f64;
        let (m0, m1) = (centroid(&groups[0]), centroid(&groups[1]));
        let across2 = (m1 - m0).try_normalize(1e-12).unwrap_or(axis);
        let across = e1 * across2.x + e2 * across2.y;
        let side = a.cross(&across);
        let mut lateral = vec![0.0; bases.len()];
        for g in &groups {
            let m = centroid(g);
            for &i in g {
                let d = bases[i] - m;
                lateral[i] = (e1 * d.x + e2 * d.y).dot(&side);
            }
        }
        Ok(Self { groups, across, lateral })
    }
}

/// Start joints of the inverse kinematics besides the hand's initial ones: the single-finger DOFs
/// at these fractions of their ranges ([`crate::precision::HandPoints::open_q`]).
pub const START_FRACTIONS: [f64; 3] = [0.25, 0.5, 0.75];

/// `Map`: the start state of Alg. 6 for a parallel grasp: the best of the inverse-kinematics runs
/// over both group assignments and the start joints, preferring collision-free starts (supervoxel
/// test), then fingertips on their targets, then the least depth plus residual.
pub fn map_parallel(
    ctx: &Context,
    groups: &FingerGroups,
    grasp: &ParallelGrasp,
    tips: &mut Tips,
) -> Result<SplitState> {
    grasp.validate()?;
    let hand = ctx.hand;
    let mut starts = vec![hand.hand().initial_q().clone()];
    for f in START_FRACTIONS {
        let q = hand.points().open_q(f);
        if !starts.contains(&q) {
            starts.push(q);
        }
    }
    let mut best: Option<((bool, bool, f64), SplitState)> = None;
    for (a, b) in [(grasp.c1, grasp.c2), (grasp.c2, grasp.c1)] {
        for q0 in &starts {
            let (residual, state) = map_one(ctx, groups, &a, &b, &grasp.approach, q0, tips)?;
            let depth = ctx.voxels.depth_of(hand, &state.config, &mut tips.poses)?;
            let score = (ctx.voxels.collides(depth), residual > ctx.voxels.tolerance(), depth + residual);
            if best.as_ref().is_none_or(|(s, _)| score.partial_cmp(s) == Some(std::cmp::Ordering::Less)) {
                best = Some((score, state));
            }
        }
    }
    best.map(|(_, s)| s).ok_or_else(|| GraspError::invalid("parallel grasp: no start configuration"))
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The weight of the normal rows of the `Map` kinematics: a fifth of the mean pad radius (m per
/// unit normal error), so alignment yields to reaching the contacts when both are not possible.
fn pad_length(hand: &SplitHand) -> f64 {
    let s = hand.points().surface();
    let pads = hand.points().pads();
    let mut sum = 0.0;
    let mut n = 0usize;
    for pad in pads {
        for &i in &pad.points {
            sum += (s.points_in_link()[i] - pad.centre_in_link).norm();
            n += 1;
        }
    }
    0.2 * (sum / n.max(1) as f64).max(1e-3)
}

/// One group assignment: group 0 at `c_a`, group 1 at `c_b`. Returns the mean fingertip-to-target
/// distance and the state.
fn map_one(
    ctx: &Context,
    groups: &FingerGroups,
    c_a: &Point3<f64>,
    c_b: &Point3<f64>,
    approach: &Vector3<f64>,
    q0: &DVector<f64>,
    tips: &mut Tips,
) -> Result<(f64, SplitState)> {
    let hand = ctx.hand;
    let h = hand.hand();
    let nf = hand.fingers();
    let nd = h.num_dofs();
    // Palm rotation: approach axis -> v_ap, across -> the contact line (normal to v_ap).
    let v_ap = approach.normalize();
    let line = (c_b - c_a) - v_ap * v_ap.dot(&(c_b - c_a));
    let u = line.normalize();
    let a_palm = h.approach_axis().into_inner();
    let palm_frame = Matrix3::from_columns(&[a_palm, groups.across, a_palm.cross(&groups.across)]);
    let world_frame = Matrix3::from_columns(&[v_ap, u, v_ap.cross(&u)]);
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        world_frame * palm_frame.transpose(),
    ));
    // Targets on the cloud.
    let side = v_ap.cross(&u);
    let mut targets = vec![Point3::origin(); nf];
    for (g, c) in groups.groups.iter().zip([c_a, c_b]) {
        for &i in g {
            targets[i] = ctx.nearest(&(c + side * groups.lateral[i])).0;
        }
    }
    // Start: joints `q0`, fingertip centroid on the contacts' midpoint.
    let mut q = q0.clone();
    hand.clamp(&mut q);
    let mut tip_points = hand.pad_centres();
    let mut config = HandConfig { palm: Isometry3::from_parts(Translation3::identity(), rot), q: q.clone() };
    hand.fingertips(&config, &tip_points, tips)?;
    let mid = Point3::from((c_a.coords + c_b.coords) * 0.5);
    let centroid = tips.f.iter().fold(Vector3::zeros(), |s, f| s + f.coords) / nf as f64;
    let mut t = mid.coords - centroid;
    let max_dt = 0.02;
    let max_dq = 0.3;
    let target_normals: Vec<Vector3<f64>> = targets.iter().map(|p| ctx.nearest(p).1).collect();
    let pads = hand.points().pads();
    let mut jac = DMatrix::zeros(6 * nf, 3 + nd);
    let mut r = DVector::zeros(6 * nf);
    let mut point_jac = nalgebra::Matrix6xX::zeros(nd);
    let length = pad_length(hand);
    let iterations = ctx.settings.map_iterations;
    let (mut it, mut seating) = (0, 0);
    while seating < (iterations / 2).max(1) {
        // The second phase seats the fingertips: positions only. A phase ends early once its
        // steps vanish (below a micrometre and a microradian).
        let w = if it < iterations { length } else { 0.0 };
        if w > 0.0 {
            it += 1;
        } else {
            seating += 1;
        }
        config = HandConfig { palm: Isometry3::from_parts(Translation3::from(t), rot), q: q.clone() };
        hand.fingertips(&config, &tip_points, tips)?;
        hand.select_tip_points(&tips.poses, &targets, &target_normals, &mut tip_points);
        hand.tips(&config, &tip_points, tips)?;
        for i in 0..nf {
            r.fixed_rows_mut::<3>(3 * i).copy_from(&(targets[i] - tips.f[i]));
            jac.view_mut((3 * i, 0), (3, 3)).copy_from(&Matrix3::identity());
            jac.view_mut((3 * i, 3), (3, nd)).copy_from(&tips.jac.rows(3 * i, 3));
            // d n_f = w x n_f = -[n_f]x J_w dq.
            h.robot().point_jacobian(&tips.poses, pads[i].link, &pads[i].centre_in_link, &mut point_jac)?;
            let nx = skew(&tips.n_f[i]);
            let rows = 3 * nf + 3 * i;
            r.fixed_rows_mut::<3>(rows).copy_from(&((-target_normals[i] - tips.n_f[i]) * w));
            let ang = -(nx * point_jac.fixed_rows::<3>(3)) * w;
            jac.view_mut((rows, 3), (3, nd)).copy_from(&ang);
        }
        let mut step = damped_solve(&jac, &r, 1e-4);
        let dt_norm = step.rows(0, 3).norm();
        if dt_norm > max_dt {
            step.rows_mut(0, 3).scale_mut(max_dt / dt_norm);
        }
        let dq_max = step.rows(3, nd).amax();
        if dq_max > max_dq {
            step.rows_mut(3, nd).scale_mut(max_dq / dq_max);
        }
        t += step.fixed_rows::<3>(0);
        q += step.rows(3, nd);
        hand.clamp(&mut q);
        if step.amax() < 1e-6 {
            if w == 0.0 {
                break;
            }
            it = iterations;
        }
    }
    config = HandConfig { palm: Isometry3::from_parts(Translation3::from(t), rot), q };
    hand.fingertips(&config, &tip_points, tips)?;
    let residual = tips.f.iter().zip(&targets).map(|(f, c)| (f - c).norm()).sum::<f64>() / nf as f64;
    let (c, n): (Vec<_>, Vec<_>) = tips.f.iter().map(|f| ctx.nearest(f)).unzip();
    hand.select_tip_points(&tips.poses, &c, &n, &mut tip_points);
    let quality = ctx.quality(&c, config.q.as_slice());
    Ok((residual, SplitState { config, c, n, tip_points, quality }))
}
