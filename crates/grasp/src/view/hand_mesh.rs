//! The hand's geometry as triangle meshes in link frames, for the 3-D viewer:
//! each link's collision elements (its visuals when it has none, as
//! [`dexplan_geometry::robot::HandSurface`] does) tessellated and merged.
//! URDF meshes above a triangle budget are simplified by vertex clustering.

use std::collections::HashMap;

use dexplan_geometry::Mesh;
use dexplan_geometry::robot::{HandModel, LinkGeometry, Region, Shape};
use dexplan_geometry::shapes::{
    BoxParams, CapsuleParams, CylinderParams, SphereParams, capsule, cuboid, cylinder, sphere,
};
use nalgebra::Point3;

use crate::error::Result;

/// Facets around a primitive's axis (a 6 mm fingertip pad stays round at 24).
const SEGMENTS: usize = 24;

/// One link's geometry, merged, in the link frame.
pub(crate) struct LinkMesh {
    /// Link index in the robot.
    pub(crate) link: usize,
    /// Link name.
    pub(crate) name: String,
    /// Its region (palm, proximal, ..., fingertip).
    pub(crate) region: Region,
    /// The merged mesh (link frame).
    pub(crate) mesh: Mesh,
}

fn primitive(shape: &Shape) -> Result<Option<Mesh>> {
    let mesh = match shape {
        Shape::Box { half_extents: h } => cuboid(&BoxParams { x: 2.0 * h.x, y: 2.0 * h.y, z: 2.0 * h.z })?,
        Shape::Cylinder { radius, length } => {
            cylinder(&CylinderParams { radius: *radius, height: *length, segments: SEGMENTS })?
        }
        Shape::Sphere { radius } => sphere(&SphereParams { radius: *radius, segments: SEGMENTS, rings: 12 })?,
        Shape::Capsule { radius, length } if *length > 0.0 => {
            capsule(&CapsuleParams { radius: *radius, length: *length, segments: SEGMENTS, rings: 6 })?
        }
        Shape::Capsule { radius, .. } => {
            sphere(&SphereParams { radius: *radius, segments: SEGMENTS, rings: 12 })?
        }
        Shape::Mesh { mesh, .. } => mesh.clone(),
    };
    Ok((!mesh.is_empty()).then_some(mesh))
}

fn elements(hand: &HandModel, l: usize) -> &[LinkGeometry] {
    let link = &hand.robot().links()[l];
    if link.collisions.is_empty() { &link.visuals } else { &link.collisions }
}

/// The links with geometry, each as one mesh in its frame; the total stays
/// within `max_triangles` (larger URDF meshes are clustered down).
pub(crate) fn link_meshes(hand: &HandModel, max_triangles: usize) -> Result<Vec<LinkMesh>> {
    let mut out = Vec::new();
    for l in 0..hand.robot().num_links() {
        let mut merged: Option<Mesh> = None;
        for el in elements(hand, l) {
            let Some(mesh) = primitive(&el.shape)? else { continue };
            let mesh = mesh.transformed(&el.link_from_geometry);
            merged = Some(match merged {
                Some(m) => m.merged(&mesh)?,
                None => mesh,
            });
        }
        if let Some(mesh) = merged {
            let link = &hand.robot().links()[l];
            out.push(LinkMesh { link: l, name: link.name.clone(), region: hand.regions()[l], mesh });
        }
    }
    let total: usize = out.iter().map(|m| m.mesh.num_triangles()).sum();
    if total > max_triangles {
        let share = max_triangles as f64 / total as f64;
        for m in &mut out {
            let budget = ((m.mesh.num_triangles() as f64 * share) as usize).max(12);
            m.mesh = simplify(&m.mesh, budget)?;
        }
    }
    Ok(out)
}

/// Vertex clustering on a grid fine enough to leave about `budget` triangles
/// (the cell size halves until the count fits; degenerate triangles dropped).
pub(crate) fn simplify(mesh: &Mesh, budget: usize) -> Result<Mesh> {
    if mesh.num_triangles() <= budget {
        return Ok(mesh.clone());
    }
    let Some(b) = mesh.aabb() else { return Ok(mesh.clone()) };
    let size = b.extent().max().max(1e-9);
    // Start coarse and refine: the largest cell size whose result fits is kept.
    let mut best: Option<Mesh> = None;
    for cells in [4usize, 8, 16, 32, 64, 128, 256] {
        let m = cluster(mesh, b.min, size / cells as f64)?;
        if m.num_triangles() > budget {
            break;
        }
        best = Some(m);
    }
    Ok(best.unwrap_or_else(|| mesh.clone()))
}

fn cluster(mesh: &Mesh, origin: Point3<f64>, cell: f64) -> Result<Mesh> {
    let mut index: HashMap<[i64; 3], u32> = HashMap::new();
    let (mut sums, mut counts): (Vec<nalgebra::Vector3<f64>>, Vec<f64>) = (Vec::new(), Vec::new());
    let remap: Vec<u32> = mesh
        .vertices()
        .iter()
        .map(|v| {
            let key = [0, 1, 2].map(|k| ((v[k] - origin[k]) / cell).floor() as i64);
            let i = *index.entry(key).or_insert_with(|| {
                sums.push(nalgebra::Vector3::zeros());
                counts.push(0.0);
                (sums.len() - 1) as u32
            });
            sums[i as usize] += v.coords;
            counts[i as usize] += 1.0;
            i
        })
        .collect();
    let vertices = sums.iter().zip(&counts).map(|(s, c)| Point3::from(s / *c)).collect();
    let triangles = mesh
        .triangles()
        .iter()
        .map(|t| t.map(|i| remap[i as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    Ok(Mesh::new(vertices, triangles)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_gripper_links_are_its_boxes_and_pads() {
        let hand = HandModel::builtin("parallel-curved").unwrap();
        let links = link_meshes(&hand, 100_000).unwrap();
        assert_eq!(links.len(), 3, "palm and two fingers");
        let palm = links.iter().find(|l| l.name == "palm").unwrap();
        // The palm body: a 36 x 78 x 50 mm box, 25 mm below the palm frame.
        let b = palm.mesh.aabb().unwrap();
        assert!((b.extent() - nalgebra::Vector3::new(0.036, 0.078, 0.05)).norm() < 1e-9);
        assert!((b.center().z + 0.025).abs() < 1e-9);
        // A finger: box + pad cylinder (radius 6 mm about x, centred at y = 6 mm, z = 40 mm).
        let left = links.iter().find(|l| l.name == "left_finger").unwrap();
        let top = left.mesh.vertices().iter().map(|v| v.z).fold(f64::MIN, f64::max);
        assert!((top - 0.046).abs() < 1e-6, "{top}");
    }

    #[test]
    fn simplify_keeps_the_shape_within_the_budget() {
        let ball = sphere(&SphereParams { radius: 0.05, segments: 96, rings: 48 }).unwrap();
        let small = simplify(&ball, 1000).unwrap();
        assert!(small.num_triangles() <= 1000 && small.num_triangles() > 50, "{}", small.num_triangles());
        let r: Vec<f64> = small.vertices().iter().map(|v| v.coords.norm()).collect();
        assert!(r.iter().all(|r| (r - 0.05).abs() < 0.01), "vertices stay near the sphere");
        assert_eq!(simplify(&ball, 1_000_000).unwrap(), ball);
    }
}
