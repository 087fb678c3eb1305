//! Colliders of mesh links (issue 6: per-link colliders from primitives or
//! convex decompositions of meshes).
//!
//! A link mesh becomes one convex hull when it is convex (hull volume within
//! 1% of the mesh volume), else parry's VHACD decomposition, the same rule as
//! for objects ([`crate::ObjectShape::from_mesh`] with
//! [`crate::Decomposition::Auto`]). A concave palm or a hooked fingertip then
//! keeps its notches instead of filling them. VHACD costs 0.1-1 s per mesh and
//! every lift test builds its hand anew, so decompositions are cached by mesh
//! content for the life of the process; VHACD is deterministic, so a cached
//! shape is the one a fresh run would compute.

use std::collections::HashMap;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::sync::{Mutex, OnceLock};

use dexplan_geometry::mesh::Mesh;
use rapier3d_f64::prelude::SharedShape;

use crate::error::{Result, SimError};
use crate::object::{Decomposition, ObjectShape};

/// VHACD voxel resolution for concave link meshes (links are small; 64 keeps
/// 1-2 mm features of a 10 cm link).
const LINK_VHACD_RESOLUTION: u32 = 64;

fn cache() -> &'static Mutex<HashMap<u64, SharedShape>> {
    static CACHE: OnceLock<Mutex<HashMap<u64, SharedShape>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Content key of a mesh: its vertex coordinates (bit patterns) and triangles.
fn mesh_key(mesh: &Mesh) -> u64 {
    let mut h = DefaultHasher::new();
    for v in mesh.vertices() {
        v.coords.iter().for_each(|c| c.to_bits().hash(&mut h));
    }
    mesh.triangles().hash(&mut h);
    h.finish()
}

/// The collider of the mesh of link `link`: its hull when convex, else a
/// compound of VHACD pieces.
pub(crate) fn mesh_collider(mesh: &Mesh, link: &str) -> Result<SharedShape> {
    let key = mesh_key(mesh);
    if let Some(shape) = cache().lock().map_err(|_| SimError::invalid("link mesh cache poisoned"))?.get(&key)
    {
        return Ok(shape.clone());
    }
    let shape = ObjectShape::from_mesh(mesh, Decomposition::Auto { resolution: LINK_VHACD_RESOLUTION }, link)
        .map_err(|e| SimError::Robot { robot: String::new(), message: format!("link '{link}': {e}") })?
        .shared()
        .clone();
    cache().lock().map_err(|_| SimError::invalid("link mesh cache poisoned"))?.insert(key, shape.clone());
    Ok(shape)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dexplan_geometry::shapes::{BoxParams, UBlockParams, cuboid, u_block};
    use rapier3d_f64::math::{Pose, Vector};

    #[test]
    fn convex_links_are_one_hull_and_concave_links_keep_their_notch() {
        let block = cuboid(&BoxParams::default()).unwrap();
        let hull = mesh_collider(&block, "block").unwrap();
        assert!(hull.as_compound().is_none(), "a box mesh is one convex hull");

        let u = u_block(&UBlockParams::default()).unwrap();
        let shape = mesh_collider(&u, "u").unwrap();
        let pieces = shape.as_compound().map_or(1, |c| c.shapes().len());
        assert!(pieces >= 2, "a U is decomposed, got {pieces} piece(s)");
        // The middle of the U's notch (above the base, between the walls) is
        // inside the U's hull but outside every piece.
        let (lo, hi) = (u.aabb().unwrap().min, u.aabb().unwrap().max);
        let notch = Vector::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), hi.z - 0.01);
        assert!(!shape.contains_point(&Pose::IDENTITY, notch), "the notch stays empty");
        let base = Vector::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z + 0.005);
        assert!(shape.contains_point(&Pose::IDENTITY, base), "the base is solid");

        let again = mesh_collider(&u, "u").unwrap();
        assert!(std::sync::Arc::ptr_eq(&shape.0, &again.0), "the second build reuses the decomposition");
    }
}
