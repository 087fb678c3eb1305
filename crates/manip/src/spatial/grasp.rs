//! Grasp map and hand Jacobian of a spatial grasp (thesis eqs. 7.1-7.2, point contacts with
//! friction), in preallocated buffers.
//!
//! Contact `i` at `c_i` with unit normal `n_i` into the object and tangents `t1_i`, `t2_i`
//! ([`contact_frame`]) carries `f_i = (f_t1, f_t2, f_n)`; `G_i = [t1 t2 n ; r x t1, r x t2,
//! r x n]` with `r = c_i - o` (the column order of `dexplan_grasp::quality::GraspMap`, test
//! `grasp_map_is_the_quality_crates`), and the hand Jacobian rows are `t1^T J_v`, `t2^T J_v`,
//! `n^T J_v` of the contact point's Jacobian, so that `J_h q_dot = G^T V` (7.2) for sticking
//! contacts with `V = (v, omega)` of the object origin (world frame).

use dexplan_geometry::robot::RobotModel;
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3xX, Matrix6, Point3, UnitQuaternion, Vector3, Vector6};

use crate::error::{ManipError, Result};

/// A spatial contact: point and unit normal into the object (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialContact {
    /// Contact point (m).
    pub point: Point3<f64>,
    /// Unit normal into the object.
    pub normal: Vector3<f64>,
}

/// Tangents `(t1, t2)` with `(t1, t2, n)` right-handed: `t1` is horizontal unless `n` is vertical.
pub fn contact_frame(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let t1 = n.cross(&Vector3::z()).try_normalize(1e-9).unwrap_or_else(|| n.cross(&Vector3::x()).normalize());
    (t1, n.cross(&t1))
}

/// The rotation error `log(R_ref R^T)` as a world-frame rotation vector.
pub fn rotation_error(reference: &UnitQuaternion<f64>, actual: &UnitQuaternion<f64>) -> Vector3<f64> {
    (reference * actual.inverse()).scaled_axis()
}

/// Buffers and results of the spatial grasp terms (no allocation after [`SpatialGrasp::new`]).
#[derive(Debug, Clone)]
pub struct SpatialGrasp {
    world_from_base: Isometry3<f64>,
    links: Vec<usize>,
    poses: Vec<Isometry3<f64>>,
    jac: Matrix3xX<f64>,
    /// Grasp map `G` (6 x 3 n_c).
    pub g: DMatrix<f64>,
    /// Hand Jacobian `J_h` (3 n_c x n_q).
    pub jh: DMatrix<f64>,
}

impl SpatialGrasp {
    /// Buffers for `robot` with contact `i` on link `links[i]`, the robot's root at `world_from_base`.
    pub fn new(robot: &RobotModel, world_from_base: Isometry3<f64>, links: &[usize]) -> Result<Self> {
        if let Some(&l) = links.iter().find(|&&l| l >= robot.num_links()) {
            return Err(ManipError::invalid(format!("contact link {l} out of range")));
        }
        let nc = links.len();
        Ok(Self {
            world_from_base,
            links: links.to_vec(),
            poses: vec![Isometry3::identity(); robot.num_links()],
            jac: Matrix3xX::zeros(robot.num_dofs()),
            g: DMatrix::zeros(6, 3 * nc),
            jh: DMatrix::zeros(3 * nc, robot.num_dofs()),
        })
    }

    /// Number of contacts.
    pub fn num_contacts(&self) -> usize {
        self.links.len()
    }

    /// `world_from_link` of every link at the last [`Self::update`].
    pub fn link_poses(&self) -> &[Isometry3<f64>] {
        &self.poses
    }

    /// Recomputes `G` and `J_h` at `q` for `contacts` (one per link) about `origin`.
    pub fn update(
        &mut self,
        robot: &RobotModel,
        q: &[f64],
        contacts: &[SpatialContact],
        origin: &Point3<f64>,
    ) -> Result<()> {
        if contacts.len() != self.links.len() {
            return Err(ManipError::invalid(format!(
                "{} contacts for {} contact links",
                contacts.len(),
                self.links.len()
            )));
        }
        robot.link_poses(&self.world_from_base, q, &mut self.poses)?;
        for (i, c) in contacts.iter().enumerate() {
            let (t1, t2) = contact_frame(&c.normal);
            let r = c.point - origin;
            let link = self.links[i];
            let p_in_link = self.poses[link].inverse_transform_point(&c.point);
            robot.point_jacobian_translational(&self.poses, link, &p_in_link, &mut self.jac)?;
            for (k, d) in [t1, t2, c.normal].iter().enumerate() {
                let m = r.cross(d);
                for row in 0..3 {
                    self.g[(row, 3 * i + k)] = d[row];
                    self.g[(row + 3, 3 * i + k)] = m[row];
                }
                for col in 0..self.jac.ncols() {
                    self.jh[(3 * i + k, col)] = d.dot(&self.jac.column(col));
                }
            }
        }
        Ok(())
    }

    /// Least-squares object twist `(G G^T)^-1 G J_h q_dot` (7.2); `tmp` has 3 n_c entries.
    pub fn object_velocity(&self, qd: &[f64], tmp: &mut DVector<f64>) -> Vector6<f64> {
        for r in 0..self.jh.nrows() {
            tmp[r] = (0..self.jh.ncols()).map(|k| self.jh[(r, k)] * qd[k]).sum();
        }
        let mut b = Vector6::zeros();
        let mut ggt = Matrix6::zeros();
        for c in 0..self.g.ncols() {
            let col = Vector6::from_iterator((0..6).map(|r| self.g[(r, c)]));
            b += col * tmp[c];
            ggt += col * col.transpose();
        }
        ggt.try_inverse().map_or_else(Vector6::zeros, |inv| inv * b)
    }

    /// Joint torques `J_h^T f` of contact forces `f` (3 n_c), written into `tau`.
    pub fn torques(&self, f: &DVector<f64>, tau: &mut [f64]) {
        for (k, t) in tau.iter_mut().enumerate() {
            *t = (0..self.jh.nrows()).map(|r| self.jh[(r, k)] * f[r]).sum();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dexplan_geometry::robot::HandModel;
    use dexplan_grasp::quality::{Contact, GraspMap, WrenchSettings};

    fn contacts() -> Vec<SpatialContact> {
        (0..4)
            .map(|i| {
                let a = 0.3 + i as f64 * std::f64::consts::FRAC_PI_2;
                let p = Point3::new(0.035 * a.cos(), 0.035 * a.sin(), 0.06 + 0.002 * i as f64);
                SpatialContact { point: p, normal: -Vector3::new(a.cos(), a.sin(), 0.1).normalize() }
            })
            .collect()
    }

    #[test]
    fn grasp_map_is_the_quality_crates() {
        let cs = contacts();
        let o = Point3::new(0.001, -0.002, 0.06);
        let hand = HandModel::load("four-finger-12dof").unwrap();
        let tips: Vec<usize> = hand.fingers().iter().map(|f| f.tip).collect();
        let mut sg = SpatialGrasp::new(hand.robot(), Isometry3::identity(), &tips).unwrap();
        sg.update(hand.robot(), &[0.3; 12], &cs, &o).unwrap();
        let spatial: Vec<Contact> = cs
            .iter()
            .map(|c| {
                let mut s = Contact::with_friction(c.point, c.normal, 0.5).unwrap();
                s.tangent = Some(contact_frame(&c.normal).0);
                s
            })
            .collect();
        let settings = WrenchSettings { center: o, torque_scale: 1.0, ..Default::default() };
        let gs = GraspMap::new(&spatial, &settings).unwrap();
        assert!((gs.matrix() - &sg.g).amax() < 1e-12, "{}\n{}", gs.matrix(), sg.g);
    }

    /// (7.2) by finite differences on the four-finger hand: `J_h q_dot` against the contact
    /// points' motion, and the least-squares twist inverts `G^T`.
    #[test]
    fn hand_jacobian_matches_finite_differences_and_twist_inverts() {
        let hand = HandModel::load("four-finger-12dof").unwrap();
        let robot = hand.robot();
        let tips: Vec<usize> = hand.fingers().iter().map(|f| f.tip).collect();
        let q: Vec<f64> = (0..12).map(|k| 0.2 + 0.05 * k as f64).collect();
        let mut poses = vec![Isometry3::identity(); robot.num_links()];
        robot.link_poses(&Isometry3::identity(), &q, &mut poses).unwrap();
        let tip_pt = Point3::new(0.0, 0.0, 0.036);
        let cs: Vec<SpatialContact> = tips
            .iter()
            .map(|&l| {
                let p = poses[l] * tip_pt;
                SpatialContact { point: p, normal: -Vector3::new(p.x, p.y, 0.0).normalize() }
            })
            .collect();
        let o = Point3::new(0.0, 0.0, 0.07);
        let mut sg = SpatialGrasp::new(robot, Isometry3::identity(), &tips).unwrap();
        sg.update(robot, &q, &cs, &o).unwrap();
        let qd: Vec<f64> = (0..12).map(|k| ((k * 7) % 5) as f64 * 0.2 - 0.4).collect();
        let eps = 1e-6;
        let at = |s: f64, l: usize| {
            let qs: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + s * b).collect();
            let mut ps = vec![Isometry3::identity(); robot.num_links()];
            robot.link_poses(&Isometry3::identity(), &qs, &mut ps).unwrap();
            ps[l] * tip_pt
        };
        for (i, &l) in tips.iter().enumerate() {
            let v = (at(eps, l) - at(-eps, l)) / (2.0 * eps);
            let (t1, t2) = contact_frame(&cs[i].normal);
            for (k, d) in [t1, t2, cs[i].normal].iter().enumerate() {
                let jq: f64 = (0..12).map(|c| sg.jh[(3 * i + k, c)] * qd[c]).sum();
                assert!((jq - d.dot(&v)).abs() < 1e-8, "contact {i} row {k}");
            }
        }
        let twist = Vector6::new(0.01, -0.02, 0.005, 0.3, -0.1, 0.4);
        let jinv = sg.jh.clone().pseudo_inverse(1e-12).unwrap();
        let qd_obj = &jinv * (sg.g.transpose() * DVector::from_column_slice(twist.as_slice()));
        let mut tmp = DVector::zeros(12);
        let est = sg.object_velocity(qd_obj.as_slice(), &mut tmp);
        assert!((est - twist).norm() < 1e-8, "{est} vs {twist}");
    }

    #[test]
    fn rotation_error_is_the_relative_rotation_vector() {
        let a = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5);
        let b = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2);
        assert!((rotation_error(&a, &b) - Vector3::new(0.0, 0.0, 0.3)).norm() < 1e-12);
        let (t1, t2) = contact_frame(&Vector3::new(0.0, 0.0, 1.0));
        assert!((t1.cross(&t2) - Vector3::z()).norm() < 1e-12);
    }
}
