//! Point Jacobians with respect to the actuated DOFs.
//!
//! For a point `p` fixed on a link, the geometric Jacobian column of a
//! movable joint `j` on the path from the root is `[a_j x (p - o_j); a_j]`
//! for a revolute joint (world axis `a_j` through `o_j`) and `[a_j; 0]` for a
//! prismatic one. A joint coupled to DOF `k` by `q_j = m q_k + c` adds
//! `m` times its column to column `k` (chain rule through the mimic
//! multiplier). Rows 0-2 are the point's linear velocity, rows 3-5 the link's
//! angular velocity, both in the frame of the link poses (the world frame of
//! [`RobotModel::link_poses`]). This is the `J_i^v` of thesis eq. 5.4 / 6.4a.

use nalgebra::{Isometry3, Matrix6xX, Point3, Vector3};

use super::{JointKind, RobotModel};
use crate::error::{GeometryError, Result};

impl RobotModel {
    /// The 6 x n_act Jacobian of the point `point_in_link` (link frame) fixed
    /// on link `link`, with respect to the actuated DOFs, given the link
    /// poses computed by [`RobotModel::link_poses`] for the same `q_act`.
    /// `out` must be 6 x [`RobotModel::num_dofs`]; it is overwritten. Does not
    /// allocate.
    ///
    /// ```
    /// # use dexplan_geometry::robot::RobotModel;
    /// # use nalgebra::{Isometry3, Matrix6xX, Point3};
    /// let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
    ///   <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
    ///   <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>"#;
    /// let robot = RobotModel::from_urdf_str(urdf, None, "inline").unwrap();
    /// let mut poses = vec![Isometry3::identity(); 2];
    /// robot.link_poses(&Isometry3::identity(), &[0.0], &mut poses).unwrap();
    /// let mut jac = Matrix6xX::zeros(1);
    /// robot.point_jacobian(&poses, 1, &Point3::new(0.1, 0.0, 0.0), &mut jac).unwrap();
    /// assert!((jac[(1, 0)] - 0.1).abs() < 1e-15 && (jac[(5, 0)] - 1.0).abs() < 1e-15);
    /// ```
    pub fn point_jacobian(
        &self,
        poses: &[Isometry3<f64>],
        link: usize,
        point_in_link: &Point3<f64>,
        out: &mut Matrix6xX<f64>,
    ) -> Result<()> {
        if poses.len() != self.links.len() {
            return Err(GeometryError::invalid(format!(
                "robot '{}': {} link poses given, expected {}",
                self.name,
                poses.len(),
                self.links.len()
            )));
        }
        if link >= self.links.len() {
            return Err(GeometryError::invalid(format!(
                "robot '{}': link index {link} out of range ({} links)",
                self.name,
                self.links.len()
            )));
        }
        if out.ncols() != self.dofs.len() {
            return Err(GeometryError::invalid(format!(
                "robot '{}': Jacobian buffer has {} columns, expected {} (actuated DOFs)",
                self.name,
                out.ncols(),
                self.dofs.len()
            )));
        }
        out.fill(0.0);
        self.for_each_chain_column(poses, link, point_in_link, |dof, multiplier, lin, ang| {
            let mut col = out.column_mut(dof);
            for k in 0..3 {
                col[k] += multiplier * lin[k];
                col[k + 3] += multiplier * ang[k];
            }
        });
        Ok(())
    }

    /// The 3 x n_act translational part only (rows 0-2 of
    /// [`RobotModel::point_jacobian`]), written into `out` (3 x n_act).
    pub fn point_jacobian_translational(
        &self,
        poses: &[Isometry3<f64>],
        link: usize,
        point_in_link: &Point3<f64>,
        out: &mut nalgebra::Matrix3xX<f64>,
    ) -> Result<()> {
        if poses.len() != self.links.len() || link >= self.links.len() || out.ncols() != self.dofs.len() {
            return Err(GeometryError::invalid(format!(
                "robot '{}': translational Jacobian needs {} poses, a link below {} and {} columns",
                self.name,
                self.links.len(),
                self.links.len(),
                self.dofs.len()
            )));
        }
        out.fill(0.0);
        self.for_each_chain_column(poses, link, point_in_link, |dof, multiplier, lin, _| {
            let mut col = out.column_mut(dof);
            col += lin * multiplier;
        });
        Ok(())
    }

    /// Walks the movable joints from `link` to the root and calls
    /// `column(dof, multiplier, linear, angular)` with each joint's velocity
    /// contribution to the world point `poses[link] * point_in_link` (inputs
    /// already checked by the callers).
    fn for_each_chain_column(
        &self,
        poses: &[Isometry3<f64>],
        link: usize,
        point_in_link: &Point3<f64>,
        mut column: impl FnMut(usize, f64, Vector3<f64>, Vector3<f64>),
    ) {
        let p = poses[link] * point_in_link;
        let mut cur = self.links[link].parent_joint;
        while let Some(ji) = cur {
            let j = &self.joints[ji];
            if let Some(c) = j.coupling {
                let frame = &poses[j.child];
                let a = frame.rotation * j.axis.into_inner();
                let (lin, ang) = match j.kind {
                    JointKind::Prismatic => (a, Vector3::zeros()),
                    _ => (a.cross(&(p.coords - frame.translation.vector)), a),
                };
                column(c.dof, c.multiplier, lin, ang);
            }
            cur = self.links[j.parent].parent_joint;
        }
    }
}
