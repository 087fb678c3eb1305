//! Geometric grasp qualities of the finger-splitting and finger-gait planners.
//!
//! - `Q_o`, object grasp quality (thesis ch. 4 eq. 4.4 and ch. 9 eq. 9.1, after
//!   ref. [91]): twice the area of the contact triangle, `Q_o = 2 Area(c_1, c_2, c_3)`.
//!   With more than three contacts (ch. 9 projects the extra contact onto the
//!   plane of the others) the contacts are projected onto their least-squares
//!   plane and twice the area of the convex hull of the projections is returned.
//! - `Q_h`, hand manipulability as deviation from the joint centres (ch. 4 and
//!   ch. 9, after ref. [54]):
//!   `Q_h = -0.5 sum_j ((q_j - qbar_j) / (q_max,j - q_min,j))^2`, `qbar = (q_max + q_min)/2`.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

use crate::error::{GraspError, Result};

/// Object grasp quality `Q_o` = 2 x area of the contact triangle / polygon
/// (0 for fewer than three points or non-finite input).
///
/// ```
/// use dexplan_grasp::quality::contact_polygon_quality;
/// use nalgebra::Point3;
/// let q = contact_polygon_quality(&[Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0)]);
/// assert!((q - 1.0).abs() < 1e-12); // area 0.5
/// ```
pub fn contact_polygon_quality(points: &[Point3<f64>]) -> f64 {
    if points.len() < 3 || !points.iter().all(|p| p.coords.iter().all(|v| v.is_finite())) {
        return 0.0;
    }
    if points.len() == 3 {
        return (points[1] - points[0]).cross(&(points[2] - points[0])).norm();
    }
    let centroid = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / points.len() as f64;
    let mut scatter = Matrix3::zeros();
    for p in points {
        let d = p.coords - centroid;
        scatter += d * d.transpose();
    }
    let eig = SymmetricEigen::new(scatter);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let u: Vector3<f64> = eig.eigenvectors.column(order[0]).into();
    let v: Vector3<f64> = eig.eigenvectors.column(order[1]).into();
    let mut flat: Vec<[f64; 2]> =
        points.iter().map(|p| [(p.coords - centroid).dot(&u), (p.coords - centroid).dot(&v)]).collect();
    2.0 * convex_polygon_area(&mut flat)
}

/// Area of the convex hull of 2-D points.
fn convex_polygon_area(pts: &mut [[f64; 2]]) -> f64 {
    let mut hull = pts.to_vec();
    convex_hull_2d(&mut hull);
    let n = hull.len();
    if n < 3 {
        return 0.0;
    }
    let twice: f64 = (0..n).map(|i| cross_2d([0.0, 0.0], hull[i], hull[(i + 1) % n])).sum();
    0.5 * twice.abs()
}

/// `(a - o) x (b - o)`: positive when `o, a, b` turn counter-clockwise.
pub fn cross_2d(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Replaces `pts` by their counter-clockwise convex hull (Andrew's monotone
/// chain; duplicate and collinear points dropped; fewer than 3 distinct
/// points are left sorted as they are).
pub fn convex_hull_2d(pts: &mut Vec<[f64; 2]>) {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return;
    }
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(pts.len() + 1);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && cross_2d(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    *pts = hull;
}

/// Hand manipulability `Q_h` (<= 0; 0 with every joint at its centre).
///
/// Joints with `q_max == q_min` contribute 0. Errors on mismatched lengths,
/// non-finite values or `q_max < q_min`.
///
/// ```
/// use dexplan_grasp::quality::joint_centre_quality;
/// // One joint at its upper limit: -0.5 * (0.5)^2.
/// let q = joint_centre_quality(&[1.0, 0.0], &[-1.0, -1.0], &[1.0, 1.0]).unwrap();
/// assert!((q + 0.125).abs() < 1e-12);
/// ```
pub fn joint_centre_quality(q: &[f64], q_min: &[f64], q_max: &[f64]) -> Result<f64> {
    if q.len() != q_min.len() || q.len() != q_max.len() {
        return Err(GraspError::invalid(format!(
            "joint_centre_quality: {} joint values but {} lower and {} upper limits",
            q.len(),
            q_min.len(),
            q_max.len()
        )));
    }
    let mut sum = 0.0;
    for (j, ((&v, &lo), &hi)) in q.iter().zip(q_min).zip(q_max).enumerate() {
        if !(v.is_finite() && lo.is_finite() && hi.is_finite()) || hi < lo {
            return Err(GraspError::invalid(format!(
                "joint_centre_quality: joint {j}: value {v}, limits [{lo}, {hi}] must be finite with min <= max"
            )));
        }
        let range = hi - lo;
        if range > 0.0 {
            let d = (v - 0.5 * (hi + lo)) / range;
            sum += d * d;
        }
    }
    Ok(-0.5 * sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_polygon_quality() {
        // Unit square in a tilted plane with a centre point: area 1, Q_o = 2.
        let rot = nalgebra::Rotation3::from_euler_angles(0.3, -0.8, 1.1);
        let pts: Vec<Point3<f64>> = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]]
            .iter()
            .map(|p| rot * Point3::new(p[0], p[1], 0.0) + Vector3::new(2.0, -1.0, 0.5))
            .collect();
        assert!((contact_polygon_quality(&pts) - 2.0).abs() < 1e-9);
    }

    #[test]
    fn degenerate_polygons_are_zero() {
        assert_eq!(contact_polygon_quality(&[]), 0.0);
        let line: Vec<Point3<f64>> = (0..5).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
        assert!(contact_polygon_quality(&line).abs() < 1e-12);
        assert!(contact_polygon_quality(&line[..3]).abs() < 1e-12);
        let same = [Point3::new(1.0, 1.0, 1.0); 4];
        assert_eq!(contact_polygon_quality(&same), 0.0);
    }

    #[test]
    fn joint_centre_quality_errors_and_zero_range() {
        assert!(joint_centre_quality(&[0.0], &[], &[]).is_err());
        assert!(joint_centre_quality(&[0.0], &[1.0], &[0.0]).is_err());
        assert_eq!(joint_centre_quality(&[0.3], &[0.3], &[0.3]).unwrap(), 0.0);
        assert_eq!(joint_centre_quality(&[0.0, 1.0], &[-1.0, 0.0], &[1.0, 2.0]).unwrap(), 0.0);
    }
}
