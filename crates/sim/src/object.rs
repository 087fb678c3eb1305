//! Object geometry for simulation: primitives, meshes (convex hull or
//! parry's VHACD convex decomposition) and point clouds (convex hull of the
//! cloud or of each of its clusters).
//!
//! The thesis scenes (ch. 2-6) are single objects on a table and cluttered
//! bins; object colliders must be convex pieces for stable, fast contact.

use dexplan_geometry::{Mesh, PointCloud};
use nalgebra::{Point3, Vector3};
use rapier3d_f64::parry::transformation::vhacd::VHACDParameters;
use rapier3d_f64::prelude::*;

use crate::convert::point_to;
use crate::error::{Result, SimError};

/// How a mesh becomes convex colliders.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decomposition {
    /// One convex hull of all vertices (fast; fills concavities).
    ConvexHull,
    /// VHACD approximate convex decomposition at the given voxel
    /// resolution (64 is parry's default; 32 is about 4x faster).
    Vhacd {
        /// Voxel resolution along the longest side.
        resolution: u32,
    },
    /// The hull when the mesh is convex (closed mesh volume within 1% of
    /// its hull's), else VHACD at the given resolution: voxelisation
    /// roughens convex objects (a box became 11 pieces at resolution 32).
    Auto {
        /// VHACD resolution for non-convex meshes.
        resolution: u32,
    },
}

/// A convex piece as a triangle mesh: vertices (object frame) and triangles.
pub type ConvexPiece = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// The collision shape of a free object, in the object frame.
#[derive(Clone)]
pub struct ObjectShape {
    shape: SharedShape,
    volume: f64,
    pieces: usize,
}

impl std::fmt::Debug for ObjectShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObjectShape").field("volume", &self.volume).field("pieces", &self.pieces).finish()
    }
}

impl ObjectShape {
    fn from_shared(shape: SharedShape, pieces: usize, name: &str) -> Result<Self> {
        let volume = shape.mass_properties(1.0).mass();
        if !(volume.is_finite() && volume > 0.0) {
            return Err(SimError::Object {
                name: name.into(),
                message: "the collision shape has no volume".into(),
            });
        }
        Ok(Self { shape, volume, pieces })
    }

    /// A box with the given half extents.
    pub fn cuboid(half_extents: Vector3<f64>) -> Result<Self> {
        if !half_extents.iter().all(|h| h.is_finite() && *h > 0.0) {
            return Err(SimError::invalid(format!(
                "box half extents must be positive, got {half_extents:?}"
            )));
        }
        Self::from_shared(SharedShape::cuboid(half_extents.x, half_extents.y, half_extents.z), 1, "box")
    }

    /// A sphere.
    pub fn ball(radius: f64) -> Result<Self> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(SimError::invalid(format!("sphere radius must be positive, got {radius}")));
        }
        Self::from_shared(SharedShape::ball(radius), 1, "sphere")
    }

    /// A cylinder along the object's z axis.
    pub fn cylinder_z(radius: f64, length: f64) -> Result<Self> {
        if !(radius.is_finite() && radius > 0.0 && length.is_finite() && length > 0.0) {
            return Err(SimError::invalid(format!(
                "cylinder radius {radius} and length {length} must be positive"
            )));
        }
        // parry cylinders run along y: take the convex hull of a z-aligned polygon prism instead.
        let n = 32;
        let mut pts = Vec::with_capacity(2 * n);
        for i in 0..n {
            let a = i as f64 * std::f64::consts::TAU / n as f64;
            for z in [-length / 2.0, length / 2.0] {
                pts.push(Point3::new(radius * a.cos(), radius * a.sin(), z));
            }
        }
        Self::hull(&pts, "cylinder")
    }

    /// The convex hull of points (object frame).
    pub fn hull(points: &[Point3<f64>], name: &str) -> Result<Self> {
        if points.len() < 4 || !points.iter().all(|p| p.coords.iter().all(|c| c.is_finite())) {
            return Err(SimError::Object {
                name: name.into(),
                message: format!("a convex hull needs at least 4 finite points, got {}", points.len()),
            });
        }
        let pts: Vec<_> = points.iter().map(point_to).collect();
        let shape = SharedShape::convex_hull(&pts).ok_or_else(|| SimError::Object {
            name: name.into(),
            message: "the points are degenerate (coplanar or collinear): no convex hull".into(),
        })?;
        Self::from_shared(shape, 1, name)
    }

    /// A mesh, as one hull or as a VHACD decomposition.
    pub fn from_mesh(mesh: &Mesh, decomposition: Decomposition, name: &str) -> Result<Self> {
        if mesh.is_empty() {
            return Err(SimError::Object { name: name.into(), message: "the mesh has no triangles".into() });
        }
        match decomposition {
            Decomposition::ConvexHull => Self::hull(mesh.vertices(), name),
            Decomposition::Auto { resolution } => {
                let hull = Self::hull(mesh.vertices(), name)?;
                let v = mesh.signed_volume().abs();
                if (hull.volume() - v).abs() <= 0.01 * hull.volume() {
                    Ok(hull)
                } else {
                    Self::from_mesh(mesh, Decomposition::Vhacd { resolution }, name)
                }
            }
            Decomposition::Vhacd { resolution } => {
                if resolution < 8 {
                    return Err(SimError::invalid(format!(
                        "VHACD resolution must be at least 8, got {resolution}"
                    )));
                }
                let verts: Vec<_> = mesh.vertices().iter().map(point_to).collect();
                let params = VHACDParameters { resolution, ..VHACDParameters::default() };
                let shape = SharedShape::convex_decomposition_with_params(&verts, mesh.triangles(), &params);
                let pieces = shape.as_compound().map_or(1, |c| c.shapes().len());
                if pieces == 0 {
                    return Err(SimError::Object {
                        name: name.into(),
                        message: "VHACD produced no convex piece".into(),
                    });
                }
                Self::from_shared(shape, pieces, name)
            }
        }
    }

    /// A point cloud: the convex hull of the whole cloud, or with `labels`
    /// (one cluster label per point, e.g. from `geometry::cluster`) a
    /// compound of one hull per cluster of at least 4 points.
    pub fn from_cloud(cloud: &PointCloud, labels: Option<&[usize]>, name: &str) -> Result<Self> {
        let Some(labels) = labels else { return Self::hull(cloud.points(), name) };
        if labels.len() != cloud.len() {
            return Err(SimError::Object {
                name: name.into(),
                message: format!("{} labels for {} points", labels.len(), cloud.len()),
            });
        }
        let k = labels.iter().copied().max().map_or(0, |m| m + 1);
        let mut parts = Vec::new();
        for c in 0..k {
            let pts: Vec<_> = cloud
                .points()
                .iter()
                .zip(labels)
                .filter(|(_, l)| **l == c)
                .map(|(p, _)| point_to(p))
                .collect();
            if let Some(s) = SharedShape::convex_hull(&pts).filter(|_| pts.len() >= 4) {
                parts.push((Pose::IDENTITY, s));
            }
        }
        if parts.is_empty() {
            return Err(SimError::Object {
                name: name.into(),
                message: "no cluster yields a convex hull".into(),
            });
        }
        let n = parts.len();
        Self::from_shared(SharedShape::compound(parts), n, name)
    }

    /// Volume (m^3).
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// Number of convex pieces.
    pub fn pieces(&self) -> usize {
        self.pieces
    }

    /// Axis-aligned bounds in the object frame (min, max).
    pub fn local_bounds(&self) -> (Point3<f64>, Point3<f64>) {
        let aabb = self.shape.compute_local_aabb();
        (crate::convert::point_from(aabb.mins), crate::convert::point_from(aabb.maxs))
    }

    /// The collision shape (a compound for decompositions).
    pub(crate) fn shared(&self) -> &SharedShape {
        &self.shape
    }

    /// The convex pieces as triangle meshes in the object frame (vertices,
    /// triangles), e.g. to hand the same colliders to another simulator;
    /// a cuboid or ball is tessellated by parry.
    pub fn convex_pieces(&self) -> Vec<ConvexPiece> {
        let one = |pose: &Pose, s: &dyn Shape| -> Option<ConvexPiece> {
            let (v, t) = if let Some(c) = s.as_convex_polyhedron() {
                c.to_trimesh()
            } else if let Some(b) = s.as_cuboid() {
                b.to_trimesh()
            } else {
                s.as_ball()?.to_trimesh(16, 16)
            };
            Some((v.iter().map(|p| crate::convert::point_from(pose * *p)).collect(), t))
        };
        match self.shape.as_compound() {
            Some(c) => c.shapes().iter().filter_map(|(pose, s)| one(pose, s.as_ref())).collect(),
            None => one(&Pose::IDENTITY, self.shape.as_ref()).into_iter().collect(),
        }
    }

    pub(crate) fn parts(&self) -> std::iter::Once<&SharedShape> {
        std::iter::once(&self.shape)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_volume_is_exact_and_bad_input_is_an_error() {
        let b = ObjectShape::cuboid(Vector3::new(0.01, 0.02, 0.03)).unwrap();
        assert!((b.volume() - 8.0 * 0.01 * 0.02 * 0.03).abs() < 1e-15);
        assert!(ObjectShape::cuboid(Vector3::new(0.0, 1.0, 1.0)).is_err());
        let flat = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
        ];
        assert!(ObjectShape::hull(&flat, "flat").is_err());
    }

    #[test]
    fn cylinder_hull_volume_is_close_to_analytic() {
        let c = ObjectShape::cylinder_z(0.02, 0.1).unwrap();
        let exact = std::f64::consts::PI * 0.02 * 0.02 * 0.1;
        assert!((c.volume() / exact - 1.0).abs() < 0.01, "{} vs {exact}", c.volume());
        let (lo, hi) = c.local_bounds();
        assert!((hi.z - 0.05).abs() < 1e-9 && (lo.z + 0.05).abs() < 1e-9);
    }

    #[test]
    fn auto_decomposition_keeps_a_convex_mesh_as_one_hull() {
        let v = [
            (-1.0, -1.0, -1.0),
            (1.0, -1.0, -1.0),
            (1.0, 1.0, -1.0),
            (-1.0, 1.0, -1.0),
            (-1.0, -1.0, 1.0),
            (1.0, -1.0, 1.0),
            (1.0, 1.0, 1.0),
            (-1.0, 1.0, 1.0),
        ];
        let pts = v.iter().map(|&(x, y, z)| Point3::new(0.01 * x, 0.02 * y, 0.03 * z)).collect();
        let tris = vec![
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ];
        let mesh = Mesh::new(pts, tris).unwrap();
        let s = ObjectShape::from_mesh(&mesh, Decomposition::Auto { resolution: 32 }, "box").unwrap();
        assert_eq!(s.pieces(), 1);
        assert!((s.volume() - 8.0 * 0.01 * 0.02 * 0.03).abs() < 1e-12);
    }
}
