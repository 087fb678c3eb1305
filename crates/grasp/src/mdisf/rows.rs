//! The linearised objective of MDISF under fixed correspondences (thesis ch. 6, (6.3)-(6.12)):
//! `E = E_fit + w^2 E_col (+ E_pr) (+ E_vr)` as the squared norm of one residual vector, with its
//! Jacobians with respect to the palm motion (the rows of `A` in (6.7)) and to the DOFs (the rows
//! of `C` in (6.9)).
//!
//! Rows, in order:
//! - `E_fit` (6.3), two per correspondence `i` with fitting weight `v_i` (Fig. 6.4):
//!   `sqrt(v_i) (p_i - q_i) . n_i^q` (point to plane) and `sqrt(v_i) alpha ((R n_i^p) . n_i^q + 1)`
//!   (normal alignment, whose DOF Jacobian is the rotational Jacobian `(n^p x n^q)^T J_w`);
//! - `E_col` (6.5): the collision pairs of [`crate::precision::CollisionScene::collision_terms`]
//!   (object points inside link boxes paired with the escape face, hand points below the ground),
//!   weighted by `w`; their rows come from [`crate::precision::terms::Terms`];
//! - `E_pr` (6.11), optional: `w_pr ((R n_p) . e_z - 1)` with `n_p` the approach axis and
//!   `e_z = (0, 0, -1)` (top-down);
//! - `E_vr` (6.12), optional: `w_vr alpha_j (q_j - qbar_j) / (q_max,j - q_min,j)` per DOF,
//!   `alpha_j = 0` for spread DOFs.
//!
//! Palm motions `x = (r, dt)` rotate about a pivot (the object centre), as in ch. 5.

use dexplan_geometry::robot::HandConfig;
use nalgebra::{DMatrix, DVector, Isometry3, Matrix6xX, Point3, Vector3};

use crate::error::Result;
use crate::mdisf::hand::MdisfHand;
use crate::precision::terms::Terms;

/// One correspondence of `E_fit`: a hand point fixed on its link and its object target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitPair {
    /// Link of the hand point.
    pub link: usize,
    /// Hand point `p_i` in the link frame.
    pub point: Point3<f64>,
    /// Outward hand normal `n_i^p` in the link frame.
    pub normal: Vector3<f64>,
    /// Object point `q_i` (world).
    pub target: Point3<f64>,
    /// Outward object normal `n_i^q` (world, unit).
    pub target_normal: Vector3<f64>,
    /// `sqrt(v_i)` of the fitting weight.
    pub sqrt_weight: f64,
}

/// The fixed data of one linearisation: correspondences, collision pairs and regulation.
#[derive(Debug, Clone, Default)]
pub struct System {
    /// `E_fit` correspondences.
    pub fit: Vec<FitPair>,
    /// `E_col` pairs with the penalty weight `w` (kinds `Object` and `Ground` only).
    pub collision: Terms,
    /// `alpha` of (6.3).
    pub alpha: f64,
    /// `w_pr` of (6.11) (0: off).
    pub palm_weight: f64,
    /// `w_vr` of (6.12) (0: off).
    pub volume_weight: f64,
}

/// Buffers of [`System`] evaluations.
#[derive(Debug, Clone)]
pub struct RowScratch {
    jac: Matrix6xX<f64>,
    col_a: DMatrix<f64>,
    col_c: DMatrix<f64>,
    col_r: DVector<f64>,
}

impl RowScratch {
    /// Buffers for `nd` DOFs.
    pub fn new(nd: usize) -> Self {
        Self {
            jac: Matrix6xX::zeros(nd),
            col_a: DMatrix::zeros(0, 6),
            col_c: DMatrix::zeros(0, nd),
            col_r: DVector::zeros(0),
        }
    }
}

/// Parts of the objective (unweighted where it says so).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Parts {
    /// `E_fit` (weighted by `v_i`, as optimised).
    pub fit: f64,
    /// Mean unweighted point-to-plane distance `|(p_i - q_i) . n_i^q|` over the pairs (m).
    pub mean_distance: f64,
    /// `E_col` without the penalty weight (m^2).
    pub collision: f64,
    /// `E_pr + E_vr` as optimised.
    pub regulation: f64,
}

impl System {
    /// Residual rows.
    pub fn rows(&self, nd: usize) -> usize {
        2 * self.fit.len() + self.collision.rows() + 1 + nd
    }

    /// The residual vector at link poses `poses` and DOFs `q` into `r`.
    pub fn residuals(&self, hand: &MdisfHand, poses: &[Isometry3<f64>], q: &[f64], r: &mut DVector<f64>) {
        let nd = q.len();
        r.resize_vertically_mut(self.rows(nd), 0.0);
        let mut row = 0;
        for f in &self.fit {
            let pose = &poses[f.link];
            let p = pose * f.point;
            let m = pose.rotation * f.normal;
            r[row] = f.sqrt_weight * (p - f.target).dot(&f.target_normal);
            r[row + 1] = f.sqrt_weight * self.alpha * (m.dot(&f.target_normal) + 1.0);
            row += 2;
        }
        let nc = self.collision.rows();
        self.collision.residuals(poses, &mut r.as_mut_slice()[row..row + nc]);
        row += nc;
        r[row] = self.palm_weight * (palm_normal(hand, poses).dot(&DOWN) - 1.0);
        row += 1;
        let (lo, hi) = hand.points().limits();
        for d in 0..nd {
            r[row + d] = self.volume_weight * volume_alpha(hand, d) * (q[d] - 0.5 * (lo[d] + hi[d]))
                / (hi[d] - lo[d]).max(1e-9);
        }
    }

    /// The objective split into its parts at `poses`, `q` (`r` is scratch).
    pub fn parts(
        &self,
        hand: &MdisfHand,
        poses: &[Isometry3<f64>],
        q: &[f64],
        r: &mut DVector<f64>,
    ) -> Parts {
        self.residuals(hand, poses, q, r);
        let nf = 2 * self.fit.len();
        let nc = self.collision.rows();
        let mut mean = 0.0;
        for (k, f) in self.fit.iter().enumerate() {
            mean += (r[2 * k] / f.sqrt_weight.max(1e-300)).abs();
        }
        let w2 = (self.collision.w * self.collision.w).max(1e-300);
        Parts {
            fit: r.rows(0, nf).norm_squared(),
            mean_distance: mean / self.fit.len().max(1) as f64,
            collision: r.rows(nf, nc).norm_squared() / w2,
            regulation: r.rows(nf + nc, r.len() - nf - nc).norm_squared(),
        }
    }

    /// Palm rows `a` (rows x 6, the Jacobian with respect to `x = (r, dt)` about `pivot`) and the
    /// residuals `r0`.
    pub fn palm_rows(
        &self,
        hand: &MdisfHand,
        config: &HandConfig,
        poses: &[Isometry3<f64>],
        s: &mut RowScratch,
        a: &mut DMatrix<f64>,
        r0: &mut DVector<f64>,
    ) {
        let nd = config.q.len();
        let n = self.rows(nd);
        a.resize_mut(n, 6, 0.0);
        a.fill(0.0);
        self.residuals(hand, poses, config.q.as_slice(), r0);
        let pivot = self.collision.pivot;
        let mut row = 0;
        for f in &self.fit {
            let pose = &poses[f.link];
            let v = pose * f.point - pivot;
            let m = pose.rotation * f.normal;
            let n_q = &f.target_normal;
            let rot = v.cross(n_q) * f.sqrt_weight;
            let align = m.cross(n_q) * (f.sqrt_weight * self.alpha);
            for k in 0..3 {
                a[(row, k)] = rot[k];
                a[(row, k + 3)] = n_q[k] * f.sqrt_weight;
                a[(row + 1, k)] = align[k];
            }
            row += 2;
        }
        let nc = self.collision.rows();
        if nc > 0 {
            self.collision.ppo_rows(poses, &mut s.col_a, &mut s.col_r);
            a.view_mut((row, 0), (nc, 6)).copy_from(&s.col_a);
        }
        row += nc;
        let m = palm_normal(hand, poses);
        let pr = m.cross(&DOWN) * self.palm_weight;
        for k in 0..3 {
            a[(row, k)] = pr[k];
        }
    }

    /// Finger rows `c` (rows x nd, the Jacobian with respect to `dq` with the palm fixed) and the
    /// residuals `r0`.
    pub fn finger_rows(
        &self,
        hand: &MdisfHand,
        config: &HandConfig,
        poses: &[Isometry3<f64>],
        s: &mut RowScratch,
        c: &mut DMatrix<f64>,
        r0: &mut DVector<f64>,
    ) -> Result<()> {
        let nd = config.q.len();
        let n = self.rows(nd);
        c.resize_mut(n, nd, 0.0);
        c.fill(0.0);
        self.residuals(hand, poses, config.q.as_slice(), r0);
        let robot = hand.hand().robot();
        let mut row = 0;
        for f in &self.fit {
            robot.point_jacobian(poses, f.link, &f.point, &mut s.jac)?;
            let m = poses[f.link].rotation * f.normal;
            let axis = m.cross(&f.target_normal) * (f.sqrt_weight * self.alpha);
            let n_q = f.target_normal * f.sqrt_weight;
            for d in 0..nd {
                let col = s.jac.column(d);
                c[(row, d)] = n_q.dot(&col.fixed_rows::<3>(0));
                c[(row + 1, d)] = axis.dot(&col.fixed_rows::<3>(3));
            }
            row += 2;
        }
        let nc = self.collision.rows();
        if nc > 0 {
            self.collision.jpo_rows(hand.points(), config, poses, &mut s.jac, &mut s.col_c, &mut s.col_r)?;
            c.view_mut((row, 0), (nc, nd)).copy_from(&s.col_c.rows(0, nc));
        }
        row += nc + 1;
        let (lo, hi) = hand.points().limits();
        for d in 0..nd {
            c[(row + d, d)] = self.volume_weight * volume_alpha(hand, d) / (hi[d] - lo[d]).max(1e-9);
        }
        Ok(())
    }
}

/// `e_z` of (6.11): the top-down palm direction.
const DOWN: Vector3<f64> = Vector3::new(0.0, 0.0, -1.0);

/// `R n_p`: the approach axis of the posed palm.
fn palm_normal(hand: &MdisfHand, poses: &[Isometry3<f64>]) -> Vector3<f64> {
    let h = hand.hand();
    poses[h.palm_link()].rotation * h.approach_axis().into_inner()
}

/// `alpha_j` of (6.12): 1, or 0 for spread DOFs.
fn volume_alpha(hand: &MdisfHand, d: usize) -> f64 {
    if hand.spread()[d] { 0.0 } else { 1.0 }
}
