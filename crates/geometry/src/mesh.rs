//! `Mesh`: triangle meshes, with area-weighted surface sampling.
//!
//! Triangles are wound counter-clockwise seen from outside, so face normals
//! `(b - a) x (c - a)` point outward on closed meshes.

use nalgebra::{Isometry3, Point3, Vector3};
use rand::RngExt;

use crate::bounds::Aabb;
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};
use crate::random::rng_from_seed;

/// A triangle mesh: vertices (m) and triangles as vertex indices.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// A mesh from vertices and triangles. Fails on non-finite vertices or
    /// triangle indices out of range.
    ///
    /// ```
    /// use dexplan_geometry::Mesh;
    /// use nalgebra::Point3;
    /// let m = Mesh::new(
    ///     vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0)],
    ///     vec![[0, 1, 2]],
    /// ).unwrap();
    /// assert!((m.surface_area() - 0.5).abs() < 1e-12);
    /// assert!(Mesh::new(vec![Point3::origin()], vec![[0, 1, 2]]).is_err());
    /// ```
    pub fn new(vertices: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        if let Some(i) = vertices.iter().position(|p| !p.coords.iter().all(|v| v.is_finite())) {
            return Err(GeometryError::invalid(format!("vertex {i} has a non-finite coordinate")));
        }
        let n = vertices.len();
        if let Some((t, tri)) =
            triangles.iter().enumerate().find(|(_, tri)| tri.iter().any(|&v| v as usize >= n))
        {
            return Err(GeometryError::invalid(format!(
                "triangle {t} refers to vertex {:?} but the mesh has {n} vertices",
                tri
            )));
        }
        Ok(Self { vertices, triangles })
    }

    /// Vertices.
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// Triangles (counter-clockwise from outside).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The three corners of triangle `t`. Panics if `t` is out of range.
    pub fn triangle(&self, t: usize) -> [Point3<f64>; 3] {
        let [a, b, c] = self.triangles[t];
        [self.vertices[a as usize], self.vertices[b as usize], self.vertices[c as usize]]
    }

    /// Area-weighted (unnormalised) normal of triangle `t`: `(b - a) x (c - a)`,
    /// whose length is twice the area.
    pub fn face_cross(&self, t: usize) -> Vector3<f64> {
        let [a, b, c] = self.triangle(t);
        (b - a).cross(&(c - a))
    }

    /// Unit normal of triangle `t`, `None` for a degenerate (zero-area) triangle.
    pub fn face_normal(&self, t: usize) -> Option<Vector3<f64>> {
        let n = self.face_cross(t);
        let len = n.norm();
        (len > 0.0 && len.is_finite()).then(|| n / len)
    }

    /// Total surface area.
    pub fn surface_area(&self) -> f64 {
        (0..self.triangles.len()).map(|t| 0.5 * self.face_cross(t).norm()).sum()
    }

    /// Signed enclosed volume (positive for a closed, outward-wound mesh).
    pub fn signed_volume(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.triangle(t);
                a.coords.dot(&b.coords.cross(&c.coords)) / 6.0
            })
            .sum()
    }

    /// Number of vertices.
    pub fn num_vertices(&self) -> usize {
        self.vertices.len()
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// Whether the mesh has no triangles.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Axis-aligned bounds of the vertices.
    pub fn aabb(&self) -> Option<Aabb> {
        Aabb::of_points(&self.vertices)
    }

    /// The mesh moved rigidly.
    pub fn transformed(&self, world_from_mesh: &Isometry3<f64>) -> Self {
        Self {
            vertices: self.vertices.iter().map(|p| world_from_mesh * p).collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// The mesh scaled per axis about the origin. Negative factors mirror the
    /// mesh; an odd number of them flips the winding back to outward.
    pub fn scaled(&self, factors: Vector3<f64>) -> Result<Self> {
        if factors.iter().any(|f| !f.is_finite() || *f == 0.0) {
            return Err(GeometryError::invalid(format!(
                "scale factors must be finite and non-zero, got {factors:?}"
            )));
        }
        let vertices = self.vertices.iter().map(|p| Point3::from(p.coords.component_mul(&factors))).collect();
        let flip = factors.iter().filter(|f| **f < 0.0).count() % 2 == 1;
        let triangles = if flip {
            self.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect()
        } else {
            self.triangles.clone()
        };
        Ok(Self { vertices, triangles })
    }

    /// This mesh and `other` as one mesh (no vertex welding).
    pub fn merged(&self, other: &Mesh) -> Result<Self> {
        let offset = u32::try_from(self.vertices.len())
            .map_err(|_| GeometryError::invalid("mesh too large to merge"))?;
        let mut vertices = self.vertices.clone();
        vertices.extend_from_slice(&other.vertices);
        let mut triangles = self.triangles.clone();
        triangles.extend(other.triangles.iter().map(|t| t.map(|v| v + offset)));
        Self::new(vertices, triangles)
    }

    /// Samples `n` points uniformly by area on the surface, each with the unit
    /// normal of its triangle. Deterministic for a seed.
    ///
    /// Fails if the mesh has no triangle of positive area.
    ///
    /// ```
    /// # use dexplan_geometry::Mesh;
    /// # use nalgebra::Point3;
    /// let m = Mesh::new(
    ///     vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0)],
    ///     vec![[0, 1, 2]],
    /// ).unwrap();
    /// let c = m.sample_surface(100, 7).unwrap();
    /// assert_eq!(c.len(), 100);
    /// assert!(c.points().iter().all(|p| p.z == 0.0 && p.x + p.y <= 1.0 + 1e-12));
    /// assert_eq!(c, m.sample_surface(100, 7).unwrap());
    /// ```
    pub fn sample_surface(&self, n: usize, seed: u64) -> Result<PointCloud> {
        let mut cumulative = Vec::with_capacity(self.triangles.len());
        let mut total = 0.0;
        for t in 0..self.triangles.len() {
            let area = 0.5 * self.face_cross(t).norm();
            if area.is_finite() {
                total += area;
            }
            cumulative.push(total);
        }
        if total.is_nan() || total <= 0.0 {
            return Err(GeometryError::invalid("cannot sample a mesh with zero surface area"));
        }
        let mut rng = rng_from_seed(seed);
        let mut points = Vec::with_capacity(n);
        let mut normals = Vec::with_capacity(n);
        for _ in 0..n {
            let target = rng.random::<f64>() * total;
            // The first triangle whose cumulative area exceeds the target; a
            // zero-area triangle never is (its sum equals its predecessor's).
            let t = cumulative.partition_point(|&c| c <= target).min(self.triangles.len() - 1);
            let [a, b, c] = self.triangle(t);
            let (mut u, mut v) = (rng.random::<f64>(), rng.random::<f64>());
            if u + v > 1.0 {
                u = 1.0 - u;
                v = 1.0 - v;
            }
            points.push(a + (b - a) * u + (c - a) * v);
            normals.push(self.face_normal(t).expect("sampled triangles have positive area"));
        }
        PointCloud::with_normals(points, normals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_tetra() -> Mesh {
        Mesh::new(
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(0.0, 0.0, 1.0),
            ],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn tetra_volume_and_outward_normals() {
        let m = unit_tetra();
        assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-12);
        let centroid = Point3::new(0.25, 0.25, 0.25);
        for t in 0..4 {
            let [a, _, _] = m.triangle(t);
            assert!(m.face_normal(t).unwrap().dot(&(a - centroid)) > 0.0);
        }
    }

    #[test]
    fn mirroring_keeps_volume_positive() {
        let m = unit_tetra().scaled(Vector3::new(-1.0, 1.0, 1.0)).unwrap();
        assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-12);
    }

    #[test]
    fn sampling_skips_degenerate_triangles() {
        let m = Mesh::new(
            vec![
                Point3::origin(),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(2.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 1, 3], [0, 1, 2]],
        )
        .unwrap();
        let c = m.sample_surface(500, 1).unwrap();
        assert!(c.normals().unwrap().iter().all(|n| (n - Vector3::z()).norm() < 1e-12));
        let empty = Mesh::new(vec![Point3::origin()], vec![[0, 0, 0]]).unwrap();
        assert!(empty.sample_surface(10, 1).is_err());
    }
}
