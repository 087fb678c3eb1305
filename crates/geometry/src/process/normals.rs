//! Normal estimation by k-nearest-neighbour PCA, with orientation.
//!
//! For each point, the covariance of its `k` nearest neighbours (the point
//! itself included) is formed and the eigenvector of its smallest eigenvalue is
//! the surface normal (Hoppe et al. 1992). Normals from PCA have an arbitrary
//! sign; [`NormalOrientation`] fixes it:
//!
//! - `TowardViewpoint(v)`: each normal is flipped to face the sensor at `v`
//!   (for single-view scans).
//! - `Outward`: consistent orientation for closed objects. Starting at the
//!   point farthest from the centroid (whose outward direction is unambiguous),
//!   orientation is propagated along a minimum spanning tree of the symmetric
//!   k-NN graph with edge weight `1 - |n_i . n_j|` (Prim's algorithm), flipping
//!   each new normal to agree with its tree parent; then each connected
//!   component is flipped as a whole if most of its normals point towards its
//!   centroid.
//! - `None`: the sign the eigen-solver produced (deterministic, not meaningful).
//!
//! Degenerate neighbourhoods still give finite unit normals: collinear points
//! a perpendicular of their line, coincident points +z. The ISF/MDISF planners
//! of thesis ch. 2 and 6 need object normals `n_i^q` pointing out of the object.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use super::{check_k, pca_normal};
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};
use crate::kdtree::KdTree;

/// How estimated normals are signed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NormalOrientation {
    /// Flip each normal to point towards this viewpoint (e.g. the camera origin).
    TowardViewpoint(Point3<f64>),
    /// Consistent outward orientation for closed objects (MST propagation, then majority vote).
    Outward,
    /// Leave the eigen-solver's sign.
    None,
}

/// The cloud with normals estimated from its `k` nearest neighbours (the point
/// itself included; `k` is capped at the cloud size). Existing normals are
/// replaced. Fails on `k = 0` or a non-finite viewpoint.
///
/// ```
/// use dexplan_geometry::PointCloud;
/// use dexplan_geometry::process::{estimate_normals, NormalOrientation};
/// use nalgebra::Point3;
/// let pts: Vec<_> = (0..100).map(|i| Point3::new((i % 10) as f64, (i / 10) as f64, 0.0)).collect();
/// let cloud = PointCloud::new(pts).unwrap();
/// let view = NormalOrientation::TowardViewpoint(Point3::new(0.0, 0.0, 5.0));
/// let with_n = estimate_normals(&cloud, 8, view).unwrap();
/// assert!(with_n.normals().unwrap().iter().all(|n| (n.z - 1.0).abs() < 1e-9));
/// ```
pub fn estimate_normals(cloud: &PointCloud, k: usize, orientation: NormalOrientation) -> Result<PointCloud> {
    check_k("normal estimation k", k)?;
    if cloud.is_empty() {
        return Ok(cloud.clone().without_normals());
    }
    let tree = KdTree::new(cloud.points())?;
    estimate_normals_with_tree(cloud, &tree, k, orientation)
}

/// [`estimate_normals`] with a KD-tree already built over `cloud`'s points.
/// Fails if the tree's size differs from the cloud's.
pub fn estimate_normals_with_tree(
    cloud: &PointCloud,
    tree: &KdTree,
    k: usize,
    orientation: NormalOrientation,
) -> Result<PointCloud> {
    check_k("normal estimation k", k)?;
    if tree.len() != cloud.len() {
        return Err(GeometryError::invalid(format!(
            "KD-tree has {} points but the cloud has {}; build the tree over the same cloud",
            tree.len(),
            cloud.len()
        )));
    }
    if let NormalOrientation::TowardViewpoint(v) = orientation
        && !v.coords.iter().all(|c| c.is_finite())
    {
        return Err(GeometryError::invalid(format!("normal viewpoint must be finite, got {v}")));
    }
    let points = cloud.points();
    let n = points.len();
    let kk = k.min(n);
    let mut neighbours = vec![0u32; n * kk];
    let mut normals = vec![Vector3::z(); n];
    neighbours.par_chunks_mut(kk).zip(normals.par_iter_mut()).enumerate().for_each_init(
        || Vec::with_capacity(kk),
        |buf, (i, (nb, normal))| {
            tree.k_nearest(&points[i], kk, buf);
            for (slot, &(j, _)) in nb.iter_mut().zip(buf.iter()) {
                *slot = j as u32;
            }
            *normal = pca_normal(points, buf.iter().map(|&(j, _)| j));
        },
    );
    match orientation {
        NormalOrientation::TowardViewpoint(v) => {
            for (normal, p) in normals.iter_mut().zip(points) {
                if normal.dot(&(v - p)) < 0.0 {
                    *normal = -*normal;
                }
            }
        }
        NormalOrientation::Outward => orient_outward(points, &mut normals, &neighbours, kk),
        NormalOrientation::None => {}
    }
    PointCloud::with_normals(points.to_vec(), normals)
}

/// Symmetric adjacency (CSR) of the k-NN graph without self loops.
fn symmetric_graph(n: usize, neighbours: &[u32], kk: usize) -> (Vec<usize>, Vec<u32>) {
    let mut degree = vec![0usize; n + 1];
    for (i, nb) in neighbours.chunks(kk).enumerate() {
        for &j in nb {
            if j as usize != i {
                degree[i + 1] += 1;
                degree[j as usize + 1] += 1;
            }
        }
    }
    for i in 0..n {
        degree[i + 1] += degree[i];
    }
    let offsets = degree;
    let mut fill = offsets.clone();
    let mut adj = vec![0u32; offsets[n]];
    for (i, nb) in neighbours.chunks(kk).enumerate() {
        for &j in nb {
            if j as usize != i {
                adj[fill[i]] = j;
                fill[i] += 1;
                adj[fill[j as usize]] = i as u32;
                fill[j as usize] += 1;
            }
        }
    }
    (offsets, adj)
}

/// Consistent outward orientation; see the module documentation.
fn orient_outward(points: &[Point3<f64>], normals: &mut [Vector3<f64>], neighbours: &[u32], kk: usize) {
    let n = points.len();
    let centroid = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n as f64;
    let (offsets, adj) = symmetric_graph(n, neighbours, kk);
    // Seeds: farthest from the centroid first (ties by index).
    let mut seeds: Vec<u32> = (0..n as u32).collect();
    let dist2 = |i: u32| (points[i as usize].coords - centroid).norm_squared();
    seeds.sort_by(|&a, &b| dist2(b).total_cmp(&dist2(a)).then(a.cmp(&b)));
    let mut visited = vec![false; n];
    let mut component: Vec<u32> = Vec::with_capacity(n);
    // Max-heap of Reverse((weight bits, node, parent)); weights are in [0, 1] so
    // their bit patterns order like the values.
    let mut heap: BinaryHeap<Reverse<(u64, u32, u32)>> = BinaryHeap::new();
    for &seed in &seeds {
        if visited[seed as usize] {
            continue;
        }
        let s = seed as usize;
        if normals[s].dot(&(points[s].coords - centroid)) < 0.0 {
            normals[s] = -normals[s];
        }
        visited[s] = true;
        component.clear();
        component.push(seed);
        push_edges(seed, &offsets, &adj, normals, &visited, &mut heap);
        while let Some(Reverse((_, node, parent))) = heap.pop() {
            let j = node as usize;
            if visited[j] {
                continue;
            }
            if normals[j].dot(&normals[parent as usize]) < 0.0 {
                normals[j] = -normals[j];
            }
            visited[j] = true;
            component.push(node);
            push_edges(node, &offsets, &adj, normals, &visited, &mut heap);
        }
        // Majority vote against the component's own centroid.
        let c = component.iter().fold(Vector3::zeros(), |a, &i| a + points[i as usize].coords)
            / component.len() as f64;
        let outward: isize = component
            .iter()
            .map(|&i| {
                let d = normals[i as usize].dot(&(points[i as usize].coords - c));
                if d > 0.0 {
                    1
                } else if d < 0.0 {
                    -1
                } else {
                    0
                }
            })
            .sum();
        if outward < 0 {
            for &i in &component {
                normals[i as usize] = -normals[i as usize];
            }
        }
    }
}

fn push_edges(
    node: u32,
    offsets: &[usize],
    adj: &[u32],
    normals: &[Vector3<f64>],
    visited: &[bool],
    heap: &mut BinaryHeap<Reverse<(u64, u32, u32)>>,
) {
    let i = node as usize;
    for &j in &adj[offsets[i]..offsets[i + 1]] {
        if !visited[j as usize] {
            let w = (1.0 - normals[i].dot(&normals[j as usize]).abs()).clamp(0.0, 1.0);
            heap.push(Reverse((w.to_bits(), j, node)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_and_degenerate_clouds() {
        let c = PointCloud::new(vec![Point3::origin(); 4]).unwrap();
        assert!(estimate_normals(&c, 0, NormalOrientation::None).is_err());
        let bad_view = NormalOrientation::TowardViewpoint(Point3::new(f64::NAN, 0.0, 0.0));
        assert!(estimate_normals(&c, 3, bad_view).is_err());
        for orientation in [NormalOrientation::None, NormalOrientation::Outward] {
            let out = estimate_normals(&c, 3, orientation).unwrap();
            assert!(out.normals().unwrap().iter().all(|n| (n.norm() - 1.0).abs() < 1e-12));
        }
        let line = PointCloud::new((0..10).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect()).unwrap();
        let out = estimate_normals(&line, 4, NormalOrientation::Outward).unwrap();
        for n in out.normals().unwrap() {
            assert!((n.norm() - 1.0).abs() < 1e-12 && n.x.abs() < 1e-9);
        }
        let single = PointCloud::new(vec![Point3::new(1.0, 2.0, 3.0)]).unwrap();
        assert_eq!(estimate_normals(&single, 10, NormalOrientation::Outward).unwrap().len(), 1);
        let empty = PointCloud::default();
        assert!(estimate_normals(&empty, 5, NormalOrientation::Outward).unwrap().is_empty());
        let other = KdTree::new(&[Point3::origin()]).unwrap();
        assert!(estimate_normals_with_tree(&line, &other, 3, NormalOrientation::None).is_err());
    }
}
