//! The hand as finger splitting sees it (thesis ch. 4, Fig. 4.1): one fingertip point `f_i` and
//! artificial fingertip normal `n_f,i` per finger (the mean outward pad normal of [`HandPoints`]),
//! the stacked translational Jacobian `J_q2c` (3F x n_dof, eq. 4.3b) from the
//! hand Jacobian of [`dexplan_geometry::robot`], and a damped pseudo-inverse for the trackers.
//!
//! The fingertip point is the pad point closest to the object (smallest signed distance along the
//! contact normal), re-selected as the state moves, rather than the pad centre: a pad that cannot
//! lie flat on the surface (the BarrettHand's distal links on a small object) would otherwise
//! touch with its centre while its edge sinks into the object.

use dexplan_geometry::robot::{HandConfig, HandModel};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3xX, Point3, Vector3};

use crate::error::{GraspError, Result};
use crate::precision::{HandPoints, PrecisionSettings};
use crate::splitting::SplitSettings;
use crate::splitting::objective::Objective;

/// The hand, its pads and the objective.
#[derive(Debug, Clone)]
pub struct SplitHand {
    points: HandPoints,
    objective: Objective,
}

/// Fingertips of one configuration.
#[derive(Debug, Clone)]
pub struct Tips {
    /// `world_from_link`.
    pub poses: Vec<Isometry3<f64>>,
    /// `f_i` (world).
    pub f: Vec<Point3<f64>>,
    /// `n_f,i` (world, outward from the pad).
    pub n_f: Vec<Vector3<f64>>,
    /// `J_q2c` (3F x n_dof), palm fixed.
    pub jac: DMatrix<f64>,
    block: Matrix3xX<f64>,
}

impl SplitHand {
    /// Samples the hand surface (pads, link boxes) of a hand with at least three fingers.
    pub fn new(hand: &HandModel, s: &SplitSettings) -> Result<Self> {
        if hand.fingers().len() < 3 {
            return Err(GraspError::invalid(format!(
                "hand '{}' has {} finger(s); finger splitting needs a hand with at least 3 fingers",
                hand.name(),
                hand.fingers().len()
            )));
        }
        let points =
            HandPoints::new(hand, &PrecisionSettings { seed: s.seed, ..PrecisionSettings::default() })?;
        let (lo, hi) = points.limits();
        let objective = Objective::new(s.w1, s.w2, lo, hi);
        Ok(Self { points, objective })
    }

    /// The hand model.
    pub fn hand(&self) -> &HandModel {
        self.points.hand()
    }

    /// The sampled hand (pads, boxes).
    pub fn points(&self) -> &HandPoints {
        &self.points
    }

    /// `Q`.
    pub fn objective(&self) -> &Objective {
        &self.objective
    }

    /// Number of fingers.
    pub fn fingers(&self) -> usize {
        self.points.pads().len()
    }

    /// DOF limits.
    pub fn limits(&self) -> (&[f64], &[f64]) {
        self.points.limits()
    }

    /// Clamps `q` into the limits.
    pub fn clamp(&self, q: &mut DVector<f64>) {
        let (lo, hi) = self.limits();
        for d in 0..q.len() {
            q[d] = q[d].clamp(lo[d], hi[d]);
        }
    }

    /// Buffers for [`Self::tips`].
    pub fn tips_buffers(&self) -> Tips {
        let nd = self.hand().num_dofs();
        let nf = self.fingers();
        Tips {
            poses: vec![Isometry3::identity(); self.hand().robot().num_links()],
            f: vec![Point3::origin(); nf],
            n_f: vec![Vector3::zeros(); nf],
            jac: DMatrix::zeros(3 * nf, nd),
            block: Matrix3xX::zeros(nd),
        }
    }

    /// The pad centres (link frames): the fingertip points before any contact is known.
    pub fn pad_centres(&self) -> Vec<Point3<f64>> {
        self.points.pads().iter().map(|p| p.centre_in_link).collect()
    }

    /// Fingertips (at the link-frame points `tip_points`), normals and `J_q2c` of `config`.
    pub fn tips(&self, config: &HandConfig, tip_points: &[Point3<f64>], out: &mut Tips) -> Result<()> {
        self.fingertips(config, tip_points, out)?;
        for (i, pad) in self.points.pads().iter().enumerate() {
            self.hand().robot().point_jacobian_translational(
                &out.poses,
                pad.link,
                &tip_points[i],
                &mut out.block,
            )?;
            out.jac.view_mut((3 * i, 0), (3, out.block.ncols())).copy_from(&out.block);
        }
        Ok(())
    }

    /// Fingertip positions and normals only.
    pub fn fingertips(&self, config: &HandConfig, tip_points: &[Point3<f64>], out: &mut Tips) -> Result<()> {
        self.hand().link_poses(config, &mut out.poses)?;
        for (i, pad) in self.points.pads().iter().enumerate() {
            let pose = &out.poses[pad.link];
            out.f[i] = pose * tip_points[i];
            out.n_f[i] = pose.rotation * pad.normal_in_link;
        }
        Ok(())
    }

    /// Re-selects every finger's fingertip point: the pad point with the smallest signed distance
    /// `n_i . (p - c_i)` to its contact plane, with `poses` the link poses.
    pub fn select_tip_points(
        &self,
        poses: &[Isometry3<f64>],
        c: &[Point3<f64>],
        n: &[Vector3<f64>],
        tip_points: &mut [Point3<f64>],
    ) {
        let s = self.points.surface();
        for (i, pad) in self.points.pads().iter().enumerate() {
            let pose = &poses[pad.link];
            let mut best = (f64::INFINITY, tip_points[i]);
            for &k in &pad.points {
                let p = s.points_in_link()[k];
                let d = n[i].dot(&(pose * p - c[i]));
                if d < best.0 {
                    best = (d, p);
                }
            }
            tip_points[i] = best.1;
        }
    }
}

/// The damped least-squares solution `x` of `J x = e`: `(J^T J + lambda I) x = J^T e` with
/// `lambda = damping * trace(J^T J) / n` (the `J^-1` of the trackers, Alg. 4 line 5 and (4.10)).
pub fn damped_solve(jac: &DMatrix<f64>, e: &DVector<f64>, damping: f64) -> DVector<f64> {
    let n = jac.ncols();
    let mut jtj = jac.transpose() * jac;
    let lambda = damping * jtj.trace().max(1e-12) / n.max(1) as f64 + 1e-12;
    for d in 0..n {
        jtj[(d, d)] += lambda;
    }
    let rhs = jac.transpose() * e;
    jtj.cholesky().map(|c| c.solve(&rhs)).unwrap_or_else(|| DVector::zeros(n))
}

/// `(M + lambda I)^-1 b` for a symmetric positive semi-definite `M`.
pub fn damped_spd_solve(m: DMatrix<f64>, b: &DVector<f64>, damping: f64) -> DVector<f64> {
    let n = m.nrows();
    let mut m = m;
    let lambda = damping * m.trace().max(1e-12) / n.max(1) as f64 + 1e-12;
    for d in 0..n {
        m[(d, d)] += lambda;
    }
    m.cholesky().map(|c| c.solve(b)).unwrap_or_else(|| DVector::zeros(n))
}
