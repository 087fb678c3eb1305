//! Coupling independently actuated joints into one DOF after loading (the
//! sidecar's `[[coupling]]`, see [`super::sidecar`]): the follower becomes a
//! mimic joint of the leader, so every consumer (forward kinematics, Jacobians,
//! hand surfaces, planners, the simulator's DOF couplings) sees one DOF fewer.

use super::{JointKind, RobotModel};
use crate::error::{GeometryError, Result};

impl RobotModel {
    /// Makes the actuated joint `follower` follow `leader`:
    /// `q_follower = multiplier * q_leader + offset`, as a URDF
    /// `<mimic joint="leader" multiplier=".." offset=".."/>` on `follower`
    /// would. Joints mimicking `follower` move with the leader's DOF; the
    /// follower's DOF is removed (DOFs after it shift down by one) and the
    /// leader's DOF range is tightened to what the follower's range allows.
    ///
    /// ```
    /// use dexplan_geometry::robot::RobotModel;
    /// let urdf = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    ///   <joint name="l" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
    ///     <limit lower="0" upper="0.03" effort="1" velocity="1"/></joint>
    ///   <joint name="r" type="prismatic"><parent link="a"/><child link="c"/><axis xyz="0 -1 0"/>
    ///     <limit lower="0" upper="0.02" effort="1" velocity="1"/></joint></robot>"#;
    /// let mut robot = RobotModel::from_urdf_str(urdf, None, "inline").unwrap();
    /// assert_eq!(robot.num_dofs(), 2);
    /// robot.couple("l", "r", 1.0, 0.0).unwrap();
    /// assert_eq!(robot.num_dofs(), 1);
    /// assert_eq!(robot.dofs()[0].upper, 0.02); // the follower's limit binds
    /// let mut q = vec![0.0; 2];
    /// robot.expand_actuated(&[0.015], &mut q).unwrap();
    /// assert_eq!(q, [0.015, 0.015]);
    /// ```
    pub fn couple(&mut self, leader: &str, follower: &str, multiplier: f64, offset: f64) -> Result<()> {
        let err = |m: String| GeometryError::invalid(format!("robot '{}': coupling {m}", self.name));
        if !(multiplier.is_finite() && offset.is_finite() && multiplier != 0.0) {
            return Err(err(format!(
                "'{follower}' to '{leader}': multiplier must be finite and non-zero, offset finite"
            )));
        }
        let find = |name: &str| {
            self.joint_index(name).ok_or_else(|| {
                GeometryError::invalid(format!(
                    "robot '{}' ({}): coupling names unknown joint '{name}'",
                    self.name, self.source
                ))
            })
        };
        let (li, fi) = (find(leader)?, find(follower)?);
        let (lj, fj) = (&self.joints[li], &self.joints[fi]);
        if lj.kind == JointKind::Fixed || fj.kind == JointKind::Fixed {
            return Err(err(format!("'{follower}' to '{leader}': fixed joints cannot be coupled")));
        }
        let Some(fd) = self.dofs.iter().position(|d| d.joint == fi) else {
            return Err(err(format!(
                "'{follower}' to '{leader}': '{follower}' is not actuated (it already mimics '{}')",
                fj.mimics.as_deref().unwrap_or("?")
            )));
        };
        let lc = lj.coupling.expect("movable joints carry a coupling");
        if lc.dof == fd {
            return Err(err(format!("'{follower}' to '{leader}': both already move with DOF '{follower}'")));
        }
        // q_follower = m * (lc.m * q_L + lc.o) + o, with q_L the leader's DOF.
        let (m, o) = (multiplier * lc.multiplier, multiplier * lc.offset + offset);
        // The follower DOF's range constrains the leader DOF.
        let (flo, fhi) = (self.dofs[fd].lower, self.dofs[fd].upper);
        let (a, b) = ((flo - o) / m, (fhi - o) / m);
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        let ld = lc.dof;
        let (nlo, nhi) = (self.dofs[ld].lower.max(lo), self.dofs[ld].upper.min(hi));
        if nlo > nhi || nlo.is_nan() || nhi.is_nan() {
            return Err(err(format!(
                "'{follower}' to '{leader}': no leader value keeps both joints within their limits"
            )));
        }
        self.dofs[ld].lower = nlo;
        self.dofs[ld].upper = nhi;
        for j in &mut self.joints {
            let Some(c) = j.coupling.as_mut() else { continue };
            if c.dof == fd {
                // q_j = c.m * q_F + c.o = c.m * m * q_L + c.m * o + c.o.
                c.offset += c.multiplier * o;
                c.multiplier *= m;
                c.dof = ld;
            }
        }
        self.joints[fi].mimics = Some(leader.to_string());
        self.dofs.remove(fd);
        for j in &mut self.joints {
            if let Some(c) = j.coupling.as_mut()
                && c.dof > fd
            {
                c.dof -= 1;
            }
        }
        Ok(())
    }
}
