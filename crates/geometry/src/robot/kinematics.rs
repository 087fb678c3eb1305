//! Forward kinematics, coordinate expansion (actuated DOFs to joint
//! coordinates through mimic couplings), limit clamping, and the joint-centre
//! manipulability `Q_h` of thesis ch. 4 (Sec. 4.2) and ch. 9 (eq. 9.1):
//! `Q_h(q) = -0.5 * sum_j ((q_j - qbar_j) / (q_max,j - q_min,j))^2` with
//! `qbar_j` the middle of joint `j`'s range. It is 0 with every joint at the
//! middle of its range and decreases quadratically towards the limits.
//!
//! None of these functions allocate; lengths are checked and reported as errors.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::{Joint, JointKind, RobotModel};
use crate::error::{GeometryError, Result};

impl Joint {
    /// `joint_from_child` for joint coordinate `q` (rad or m).
    #[inline]
    pub fn motion(&self, q: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Fixed => Isometry3::identity(),
            JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axis, q),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(self.axis.into_inner() * q),
                UnitQuaternion::identity(),
            ),
        }
    }

    /// This joint's coordinate for actuated DOFs `q_act` (0 for fixed joints);
    /// callers have checked that `q_act` has one value per DOF.
    #[inline]
    pub(crate) fn value_from_actuated(&self, q_act: &[f64]) -> f64 {
        match self.coupling {
            Some(c) => c.multiplier * q_act[c.dof] + c.offset,
            None => 0.0,
        }
    }
}

impl RobotModel {
    fn check_len(&self, what: &str, got: usize, want: usize) -> Result<()> {
        if got == want {
            Ok(())
        } else {
            Err(GeometryError::invalid(format!(
                "robot '{}': {what} has length {got}, expected {want}",
                self.name
            )))
        }
    }

    fn check_act(&self, q_act: &[f64]) -> Result<()> {
        self.check_len("q_act (actuated DOFs)", q_act.len(), self.dofs.len())?;
        if q_act.iter().any(|v| !v.is_finite()) {
            return Err(GeometryError::invalid(format!(
                "robot '{}': q_act has a non-finite value",
                self.name
            )));
        }
        Ok(())
    }

    /// Joint coordinates (one per movable joint) from actuated DOFs, honouring
    /// mimic couplings. Writes into `q_joints` (length [`Self::num_joint_coords`]).
    ///
    /// ```
    /// # use dexplan_geometry::robot::HandModel;
    /// let hand = HandModel::builtin("barrett-bh8-282").unwrap();
    /// let robot = hand.robot();
    /// assert_eq!((robot.num_dofs(), robot.num_joint_coords()), (4, 8));
    /// let mut qj = vec![0.0; 8];
    /// robot.expand_actuated(&[0.5, 0.3, 0.3, 0.3], &mut qj).unwrap();
    /// assert!(qj.iter().filter(|&&v| v == 0.5).count() == 2); // the coupled spread joints
    /// ```
    pub fn expand_actuated(&self, q_act: &[f64], q_joints: &mut [f64]) -> Result<()> {
        self.check_act(q_act)?;
        self.check_len("q_joints", q_joints.len(), self.movable.len())?;
        for (slot, &ji) in q_joints.iter_mut().zip(&self.movable) {
            *slot = self.joints[ji].value_from_actuated(q_act);
        }
        Ok(())
    }

    /// Actuated DOFs read from joint coordinates (the values of the driving
    /// joints; mimic joints are ignored). Writes into `q_act`.
    pub fn actuated_from_joints(&self, q_joints: &[f64], q_act: &mut [f64]) -> Result<()> {
        self.check_len("q_joints", q_joints.len(), self.movable.len())?;
        self.check_len("q_act (actuated DOFs)", q_act.len(), self.dofs.len())?;
        for (slot, d) in q_act.iter_mut().zip(&self.dofs) {
            let c = self.joints[d.joint].coordinate.expect("DOFs are driven by movable joints");
            *slot = q_joints[c];
        }
        Ok(())
    }

    /// Poses of all links, `world_from_link`, for actuated DOFs `q_act` and
    /// the root pose `world_from_root` (`base`). `out` must have one slot per
    /// link. Does not allocate.
    ///
    /// ```
    /// # use dexplan_geometry::robot::RobotModel;
    /// # use nalgebra::{Isometry3, Vector3};
    /// let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
    ///   <joint name="j" type="prismatic"><parent link="a"/><child link="b"/>
    ///   <axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    /// let robot = RobotModel::from_urdf_str(urdf, None, "inline").unwrap();
    /// let mut poses = vec![Isometry3::identity(); 2];
    /// robot.link_poses(&Isometry3::identity(), &[0.25], &mut poses).unwrap();
    /// assert!((poses[1].translation.vector - Vector3::new(0.25, 0.0, 0.0)).norm() < 1e-15);
    /// ```
    pub fn link_poses(&self, base: &Isometry3<f64>, q_act: &[f64], out: &mut [Isometry3<f64>]) -> Result<()> {
        self.check_act(q_act)?;
        self.check_len("link pose buffer", out.len(), self.links.len())?;
        out[0] = *base;
        for j in &self.joints {
            let world_from_joint = out[j.parent] * j.parent_from_joint;
            out[j.child] = match j.kind {
                JointKind::Fixed => world_from_joint,
                _ => world_from_joint * j.motion(j.value_from_actuated(q_act)),
            };
        }
        Ok(())
    }

    /// Like [`Self::link_poses`] but from joint coordinates `q_joints` (one per
    /// movable joint; mimic relations are *not* enforced).
    pub fn link_poses_from_joints(
        &self,
        base: &Isometry3<f64>,
        q_joints: &[f64],
        out: &mut [Isometry3<f64>],
    ) -> Result<()> {
        self.check_len("q_joints", q_joints.len(), self.movable.len())?;
        self.check_len("link pose buffer", out.len(), self.links.len())?;
        if q_joints.iter().any(|v| !v.is_finite()) {
            return Err(GeometryError::invalid(format!(
                "robot '{}': q_joints has a non-finite value",
                self.name
            )));
        }
        out[0] = *base;
        for j in &self.joints {
            let q = j.coordinate.map_or(0.0, |c| q_joints[c]);
            out[j.child] = out[j.parent] * j.parent_from_joint * j.motion(q);
        }
        Ok(())
    }

    /// Clamps actuated DOFs into their limits ([`super::Dof::lower`]/`upper`)
    /// in place; NaN values are set to the middle of the range (or 0 for
    /// unbounded DOFs). Returns whether anything changed.
    pub fn clamp_actuated(&self, q_act: &mut [f64]) -> Result<bool> {
        self.check_len("q_act (actuated DOFs)", q_act.len(), self.dofs.len())?;
        let mut changed = false;
        for (v, d) in q_act.iter_mut().zip(&self.dofs) {
            let new = if v.is_nan() {
                let mid = 0.5 * (d.lower + d.upper);
                if mid.is_finite() { mid } else { 0.0 }
            } else {
                v.clamp(d.lower, d.upper)
            };
            if new != *v || v.is_nan() {
                changed = true;
            }
            *v = new;
        }
        Ok(changed)
    }

    /// Clamps joint coordinates into the joint limits in place. Returns
    /// whether anything changed.
    pub fn clamp_joints(&self, q_joints: &mut [f64]) -> Result<bool> {
        self.check_len("q_joints", q_joints.len(), self.movable.len())?;
        let mut changed = false;
        for (v, &ji) in q_joints.iter_mut().zip(&self.movable) {
            let j = &self.joints[ji];
            let new = if v.is_nan() { 0.0f64.clamp(j.lower, j.upper) } else { v.clamp(j.lower, j.upper) };
            changed |= new != *v || v.is_nan();
            *v = new;
        }
        Ok(changed)
    }

    /// Middle of every actuated DOF's range (0 for unbounded DOFs), written to `q_act`.
    pub fn dof_centres(&self, q_act: &mut [f64]) -> Result<()> {
        self.check_len("q_act (actuated DOFs)", q_act.len(), self.dofs.len())?;
        for (v, d) in q_act.iter_mut().zip(&self.dofs) {
            let mid = 0.5 * (d.lower + d.upper);
            *v = if mid.is_finite() { mid } else { 0.0 };
        }
        Ok(())
    }

    /// The joint-centre manipulability `Q_h` (thesis eq. 9.1, Sec. 4.2) at
    /// actuated DOFs `q_act`, summed over every movable joint (mimic joints
    /// included, at their coupled values) whose range is finite and positive.
    /// `Q_h <= 0`, with 0 at the centre of every range.
    ///
    /// ```
    /// # use dexplan_geometry::robot::HandModel;
    /// let hand = HandModel::builtin("three-finger-9dof").unwrap();
    /// let q0 = vec![0.0; 9];
    /// assert_eq!(hand.robot().joint_centre_manipulability(&q0).unwrap(), 0.0);
    /// let mut q = q0.clone();
    /// q[0] = std::f64::consts::FRAC_PI_2; // one joint at its upper limit (range pi)
    /// assert!((hand.robot().joint_centre_manipulability(&q).unwrap() + 0.125).abs() < 1e-12);
    /// ```
    pub fn joint_centre_manipulability(&self, q_act: &[f64]) -> Result<f64> {
        self.check_act(q_act)?;
        let mut sum = 0.0;
        for &ji in &self.movable {
            let j = &self.joints[ji];
            let range = j.upper - j.lower;
            if range.is_finite() && range > 0.0 {
                let u = (j.value_from_actuated(q_act) - 0.5 * (j.upper + j.lower)) / range;
                sum += u * u;
            }
        }
        Ok(-0.5 * sum)
    }

    /// Gradient of [`Self::joint_centre_manipulability`] with respect to the
    /// actuated DOFs (chain rule through the mimic multipliers), written to `grad`.
    pub fn joint_centre_manipulability_gradient(&self, q_act: &[f64], grad: &mut [f64]) -> Result<()> {
        self.check_act(q_act)?;
        self.check_len("gradient buffer", grad.len(), self.dofs.len())?;
        grad.fill(0.0);
        for &ji in &self.movable {
            let j = &self.joints[ji];
            let range = j.upper - j.lower;
            if let Some(c) = j.coupling
                && range.is_finite()
                && range > 0.0
            {
                let d = j.value_from_actuated(q_act) - 0.5 * (j.upper + j.lower);
                grad[c.dof] -= d / (range * range) * c.multiplier;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CHAIN: &str = r#"<robot name="chain">
      <link name="base"/><link name="l1"/><link name="l2"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
        <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
        <origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
        <mimic joint="j1" multiplier="0.5" offset="0.1"/></joint>
    </robot>"#;

    #[test]
    fn planar_chain_with_mimic_matches_hand_computation() {
        let r = RobotModel::from_urdf_str(CHAIN, None, "chain").unwrap();
        assert_eq!((r.num_dofs(), r.num_joint_coords()), (1, 2));
        let mut poses = vec![Isometry3::identity(); 3];
        let q1: f64 = 0.7;
        r.link_poses(&Isometry3::identity(), &[q1], &mut poses).unwrap();
        let q2 = 0.5 * q1 + 0.1;
        let p2 = poses[2].translation.vector;
        assert!((p2.x - 0.2 * q1.cos()).abs() < 1e-12 && (p2.y - 0.2 * q1.sin()).abs() < 1e-12);
        assert!((p2.z - 0.1).abs() < 1e-12);
        assert!((poses[2].rotation.angle() - (q1 + q2)).abs() < 1e-12);
        let mut qj = [0.0; 2];
        r.expand_actuated(&[q1], &mut qj).unwrap();
        assert_eq!(qj, [q1, q2]);
        // DOF limits tightened by the mimic's: -1 <= 0.5 q + 0.1 <= 1 -> q in [-2, 1.8].
        assert_eq!((r.dofs()[0].lower, r.dofs()[0].upper), (-2.0, 1.8));
    }

    #[test]
    fn manipulability_gradient_matches_finite_differences() {
        let r = RobotModel::from_urdf_str(CHAIN, None, "chain").unwrap();
        let q = [0.9];
        let mut g = [0.0];
        r.joint_centre_manipulability_gradient(&q, &mut g).unwrap();
        let h = 1e-6;
        let fd = (r.joint_centre_manipulability(&[q[0] + h]).unwrap()
            - r.joint_centre_manipulability(&[q[0] - h]).unwrap())
            / (2.0 * h);
        assert!((g[0] - fd).abs() < 1e-8);
    }

    #[test]
    fn wrong_lengths_and_nan_are_errors_and_clamp_fixes_nan() {
        let r = RobotModel::from_urdf_str(CHAIN, None, "chain").unwrap();
        let mut poses = vec![Isometry3::identity(); 3];
        assert!(r.link_poses(&Isometry3::identity(), &[0.0, 1.0], &mut poses).is_err());
        assert!(r.link_poses(&Isometry3::identity(), &[f64::NAN], &mut poses).is_err());
        assert!(r.link_poses(&Isometry3::identity(), &[0.0], &mut poses[..2]).is_err());
        let mut q = [f64::NAN];
        assert!(r.clamp_actuated(&mut q).unwrap());
        assert!((q[0] + 0.1).abs() < 1e-12);
        let mut q = [5.0];
        assert!(r.clamp_actuated(&mut q).unwrap());
        assert_eq!(q[0], 1.8);
    }
}
