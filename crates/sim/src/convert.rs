//! The one adapter between dexplan's nalgebra types and the glam types of
//! rapier 0.36 / parry 0.31 (docs/architecture.md: "converted only at that boundary").

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};

/// nalgebra vector -> glam vector.
pub(crate) fn vec_to(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// nalgebra point -> glam vector.
pub(crate) fn point_to(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

/// glam vector -> nalgebra vector.
pub(crate) fn vec_from(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// glam vector -> nalgebra point.
pub(crate) fn point_from(v: Vector) -> Point3<f64> {
    Point3::new(v.x, v.y, v.z)
}

/// nalgebra isometry -> rapier pose.
pub(crate) fn iso_to(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    let rot = Rotation::from_xyzw(q.i, q.j, q.k, q.w).normalize();
    Pose::from_parts(vec_to(&iso.translation.vector), rot)
}

/// rapier pose -> nalgebra isometry.
pub(crate) fn iso_from(pose: &Pose) -> Isometry3<f64> {
    let r = pose.rotation;
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z));
    Isometry3::from_parts(Translation3::from(vec_from(pose.translation)), q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isometry_round_trip_and_action_agree() {
        let iso = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.4, 0.5, -0.6));
        let pose = iso_to(&iso);
        let back = iso_from(&pose);
        assert!((back.to_homogeneous() - iso.to_homogeneous()).abs().max() < 1e-12);
        let p = Point3::new(0.3, 0.2, -0.1);
        let a = iso * p;
        let b = point_from(pose.transform_point(point_to(&p)));
        assert!((a - b).norm() < 1e-12);
    }
}
