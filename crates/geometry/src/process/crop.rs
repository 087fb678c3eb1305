//! Cropping a cloud to an axis-aligned or an oriented box (boundaries inclusive).

use nalgebra::{Isometry3, Vector3};

use crate::bounds::Aabb;
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};

/// The points inside `bounds` (inclusive), with their indices (increasing).
/// Fails if the box has non-finite corners or `min > max` on an axis.
///
/// ```
/// use dexplan_geometry::{Aabb, PointCloud};
/// use dexplan_geometry::process::crop_aabb;
/// use nalgebra::Point3;
/// let c = PointCloud::new(vec![Point3::new(0.5, 0.5, 0.5), Point3::new(2.0, 0.0, 0.0)]).unwrap();
/// let b = Aabb { min: Point3::origin(), max: Point3::new(1.0, 1.0, 1.0) };
/// let (inside, idx) = crop_aabb(&c, &b).unwrap();
/// assert_eq!((inside.len(), idx), (1, vec![0]));
/// ```
pub fn crop_aabb(cloud: &PointCloud, bounds: &Aabb) -> Result<(PointCloud, Vec<usize>)> {
    let finite = bounds.min.coords.iter().chain(bounds.max.coords.iter()).all(|v| v.is_finite());
    if !finite || (0..3).any(|i| bounds.min[i] > bounds.max[i]) {
        return Err(GeometryError::invalid(format!(
            "crop box must be finite with min <= max, got min {} max {}",
            bounds.min, bounds.max
        )));
    }
    let idx: Vec<usize> = (0..cloud.len()).filter(|&i| bounds.contains(&cloud.points()[i])).collect();
    Ok((cloud.select(&idx)?, idx))
}

/// The points inside the oriented box centred at `world_from_box` (its
/// translation is the centre, its rotation the box axes) with half edge
/// lengths `half_extents` (m), with their indices (increasing). Fails on a
/// negative or non-finite half extent or a non-finite pose.
///
/// ```
/// use dexplan_geometry::PointCloud;
/// use dexplan_geometry::process::crop_oriented_box;
/// use nalgebra::{Isometry3, Point3, Vector3};
/// let c = PointCloud::new(vec![Point3::new(0.7, 0.7, 0.0), Point3::new(0.7, -0.7, 0.0)]).unwrap();
/// // A long thin box along the x = y diagonal.
/// let pose = Isometry3::new(Vector3::zeros(), Vector3::z() * std::f64::consts::FRAC_PI_4);
/// let (inside, idx) = crop_oriented_box(&c, &pose, Vector3::new(2.0, 0.1, 0.1)).unwrap();
/// assert_eq!((inside.len(), idx), (1, vec![0]));
/// ```
pub fn crop_oriented_box(
    cloud: &PointCloud,
    world_from_box: &Isometry3<f64>,
    half_extents: Vector3<f64>,
) -> Result<(PointCloud, Vec<usize>)> {
    if !half_extents.iter().all(|h| h.is_finite() && *h >= 0.0) {
        return Err(GeometryError::invalid(format!(
            "oriented crop box half extents must be finite and >= 0, got ({}, {}, {})",
            half_extents.x, half_extents.y, half_extents.z
        )));
    }
    let pose_finite = world_from_box.translation.vector.iter().all(|v| v.is_finite())
        && world_from_box.rotation.coords.iter().all(|v| v.is_finite());
    if !pose_finite {
        return Err(GeometryError::invalid("oriented crop box pose must be finite"));
    }
    let box_from_world = world_from_box.inverse();
    let idx: Vec<usize> = (0..cloud.len())
        .filter(|&i| {
            let local = box_from_world * cloud.points()[i];
            (0..3).all(|a| local[a].abs() <= half_extents[a])
        })
        .collect();
    Ok((cloud.select(&idx)?, idx))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn validation_and_boundaries() {
        let c = PointCloud::new(vec![Point3::new(1.0, 0.0, 0.0), Point3::new(1.0 + 1e-9, 0.0, 0.0)]).unwrap();
        let b = Aabb { min: Point3::origin(), max: Point3::new(1.0, 1.0, 1.0) };
        assert_eq!(crop_aabb(&c, &b).unwrap().1, vec![0]);
        let inverted = Aabb { min: b.max, max: b.min };
        assert!(crop_aabb(&c, &inverted).is_err());
        let iso = Isometry3::identity();
        assert!(crop_oriented_box(&c, &iso, Vector3::new(-1.0, 1.0, 1.0)).is_err());
        assert!(crop_oriented_box(&c, &iso, Vector3::new(f64::NAN, 1.0, 1.0)).is_err());
        assert_eq!(crop_oriented_box(&c, &iso, Vector3::new(1.0, 0.0, 0.0)).unwrap().1, vec![0]);
    }
}
