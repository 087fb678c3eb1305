//! Axis-aligned bounds of point sets.

use nalgebra::{Point3, Vector3};

/// An axis-aligned bounding box `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Smallest coordinates.
    pub min: Point3<f64>,
    /// Largest coordinates.
    pub max: Point3<f64>,
}

impl Aabb {
    /// The bounds of a set of points, or `None` when it is empty.
    ///
    /// ```
    /// use dexplan_geometry::Aabb;
    /// use nalgebra::Point3;
    /// let b = Aabb::of_points(&[Point3::new(0.0, 1.0, 2.0), Point3::new(-1.0, 3.0, 0.0)]).unwrap();
    /// assert_eq!(b.extent().y, 2.0);
    /// ```
    pub fn of_points(points: &[Point3<f64>]) -> Option<Self> {
        let first = *points.first()?;
        let mut b = Aabb { min: first, max: first };
        for p in &points[1..] {
            b.min = b.min.inf(p);
            b.max = b.max.sup(p);
        }
        Some(b)
    }

    /// Edge lengths.
    pub fn extent(&self) -> Vector3<f64> {
        self.max - self.min
    }

    /// Centre point.
    pub fn center(&self) -> Point3<f64> {
        nalgebra::center(&self.min, &self.max)
    }

    /// Length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        self.extent().norm()
    }

    /// Whether `p` lies inside or on the boundary.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        (0..3).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }
}
