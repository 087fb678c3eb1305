//! Marching tetrahedra: the zero set of a signed function on a regular grid
//! as a closed, outward-wound triangle mesh.
//!
//! Every grid cube is split into the six tetrahedra of the Kuhn (Freudenthal)
//! triangulation, which agree on every shared face between neighbouring cubes.
//! Each tetrahedron whose corners change sign contributes one triangle (one
//! corner apart) or two (two and two); a triangle vertex is the linear zero
//! crossing on a grid edge and is shared by every tetrahedron around that
//! edge. Values of exactly zero count as outside, so every crossing lies
//! strictly inside its edge, and the grid is padded so that its border is
//! outside: each triangle edge is then shared by exactly two triangles. Each
//! triangle is oriented so that an inside corner of its tetrahedron lies
//! behind it (a tetrahedron edge crossing the triangle's plane has its ends on
//! opposite sides, so every inside corner is behind and every outside corner
//! in front). Only the largest connected component is kept.

use std::collections::HashMap;

use nalgebra::{Point3, Vector3};

use crate::error::{GeometryError, Result};
use crate::mesh::Mesh;

/// Corners (bit 0: +x, bit 1: +y, bit 2: +z) of the six Kuhn tetrahedra of a cube.
const TETS: [[usize; 4]; 6] =
    [[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]];

/// Meshes `{p : f(p) < 0}` inside `[lo, hi]` on a grid of cubes of side `cell`
/// (the box is padded by two cells).
pub(crate) fn mesh_zero_set(
    f: impl Fn(&Point3<f64>) -> f64,
    lo: Point3<f64>,
    hi: Point3<f64>,
    cell: f64,
) -> Result<Mesh> {
    if !(cell.is_finite() && cell > 0.0) {
        return Err(GeometryError::invalid(format!("mesher: cell size {cell} must be positive")));
    }
    let origin = lo - Vector3::repeat(2.0 * cell);
    let span = (hi - lo) + Vector3::repeat(4.0 * cell);
    let n = span.map(|s| (s / cell).ceil().max(1.0) as usize);
    if n.iter().product::<usize>() > 8_000_000 {
        return Err(GeometryError::invalid(format!(
            "mesher: grid of {} x {} x {} cells is too large",
            n.x, n.y, n.z
        )));
    }
    let (sx, sy) = (n.x + 1, n.y + 1);
    let id = |i: usize, j: usize, k: usize| i + sx * (j + sy * k);
    let pos = |g: usize| {
        let (i, j, k) = (g % sx, (g / sx) % sy, g / (sx * sy));
        origin + Vector3::new(i as f64, j as f64, k as f64) * cell
    };
    let total = sx * sy * (n.z + 1);
    let tiny = 1e-12 * cell;
    let values: Vec<f64> = (0..total)
        .map(|g| {
            let v = f(&pos(g));
            if v.is_nan() {
                tiny
            } else if v >= 0.0 {
                v.max(tiny)
            } else {
                v
            }
        })
        .collect();
    let mut vertices: Vec<Point3<f64>> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut on_edge: HashMap<(usize, usize), u32> = HashMap::new();
    let mut crossing = |a: usize, b: usize, vertices: &mut Vec<Point3<f64>>| -> u32 {
        let key = (a.min(b), a.max(b));
        *on_edge.entry(key).or_insert_with(|| {
            let (va, vb) = (values[key.0], values[key.1]);
            let t = (va / (va - vb)).clamp(1e-6, 1.0 - 1e-6);
            let (pa, pb) = (pos(key.0), pos(key.1));
            vertices.push(pa + (pb - pa) * t);
            (vertices.len() - 1) as u32
        })
    };
    for k in 0..n.z {
        for j in 0..n.y {
            for i in 0..n.x {
                let corner = |c: usize| id(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
                for tet in &TETS {
                    let g = tet.map(corner);
                    let inside: Vec<usize> = g.iter().copied().filter(|&v| values[v] < 0.0).collect();
                    let outside: Vec<usize> = g.iter().copied().filter(|&v| values[v] >= 0.0).collect();
                    let tris: Vec<[u32; 3]> = match inside.len() {
                        1 => {
                            let a = inside[0];
                            vec![[0, 1, 2].map(|m| crossing(a, outside[m], &mut vertices))]
                        }
                        3 => {
                            let d = outside[0];
                            vec![[0, 1, 2].map(|m| crossing(inside[m], d, &mut vertices))]
                        }
                        2 => {
                            let (a, b, c, d) = (inside[0], inside[1], outside[0], outside[1]);
                            let (ac, ad) = (crossing(a, c, &mut vertices), crossing(a, d, &mut vertices));
                            let (bd, bc) = (crossing(b, d, &mut vertices), crossing(b, c, &mut vertices));
                            vec![[ac, ad, bd], [ac, bd, bc]]
                        }
                        _ => Vec::new(),
                    };
                    let behind = pos(inside.first().copied().unwrap_or(g[0]));
                    for [p, q, r] in tris {
                        let (a, b, c) = (vertices[p as usize], vertices[q as usize], vertices[r as usize]);
                        let normal = (b - a).cross(&(c - a));
                        triangles.push(if normal.dot(&(behind - a)) > 0.0 { [p, r, q] } else { [p, q, r] });
                    }
                }
            }
        }
    }
    if triangles.is_empty() {
        return Err(GeometryError::invalid("mesher: the solid is empty at this resolution"));
    }
    Mesh::new(vertices, largest_component(&triangles)).map(compact)
}

/// The box of the grid points of `[lo, hi]` (spacing `cell`) where `f` is
/// below one cell (inside the solid or within a cell of it), grown by a cell;
/// `(lo, hi)` when there is none. With `f` a distance bound, every part of
/// the solid is within half a cell diagonal of such a point.
pub(crate) fn tight_bounds(
    f: impl Fn(&Point3<f64>) -> f64,
    lo: Point3<f64>,
    hi: Point3<f64>,
    cell: f64,
) -> (Point3<f64>, Point3<f64>) {
    let n = ((hi - lo) / cell).map(|s| s.ceil().max(1.0) as usize);
    let mut found: Option<(Point3<f64>, Point3<f64>)> = None;
    for k in 0..=n.z {
        for j in 0..=n.y {
            for i in 0..=n.x {
                let p = lo + Vector3::new(i as f64, j as f64, k as f64) * cell;
                if f(&p) < cell {
                    found = Some(found.map_or((p, p), |(a, b)| (a.inf(&p), b.sup(&p))));
                }
            }
        }
    }
    found.map_or((lo, hi), |(a, b)| (a - Vector3::repeat(cell), b + Vector3::repeat(cell)))
}

/// The triangles of the edge-connected component with the most triangles.
fn largest_component(triangles: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let nv = triangles.iter().flatten().map(|&v| v as usize + 1).max().unwrap_or(0);
    let mut parent: Vec<usize> = (0..nv).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for t in triangles {
        let r0 = find(&mut parent, t[0] as usize);
        for &v in &t[1..] {
            let r = find(&mut parent, v as usize);
            parent[r] = r0;
        }
    }
    let mut count: HashMap<usize, usize> = HashMap::new();
    for t in triangles {
        *count.entry(find(&mut parent, t[0] as usize)).or_default() += 1;
    }
    let best = count.iter().max_by_key(|&(root, c)| (*c, std::cmp::Reverse(*root))).map(|(r, _)| *r);
    triangles.iter().copied().filter(|t| Some(find(&mut parent, t[0] as usize)) == best).collect()
}

/// The mesh without unreferenced vertices (indices renumbered in order of first use).
fn compact(mesh: Mesh) -> Mesh {
    let mut map: HashMap<u32, u32> = HashMap::new();
    let mut vertices = Vec::new();
    let triangles: Vec<[u32; 3]> = mesh
        .triangles()
        .iter()
        .map(|t| {
            t.map(|v| {
                *map.entry(v).or_insert_with(|| {
                    vertices.push(mesh.vertices()[v as usize]);
                    (vertices.len() - 1) as u32
                })
            })
        })
        .collect();
    Mesh::new(vertices, triangles).unwrap_or(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ball_is_closed_with_its_volume() {
        let m = mesh_zero_set(
            |p| p.coords.norm() - 0.5,
            Point3::new(-0.5, -0.5, -0.5),
            Point3::new(0.5, 0.5, 0.5),
            0.04,
        )
        .unwrap();
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.125;
        assert!((m.signed_volume() - exact).abs() < 0.02 * exact, "volume {}", m.signed_volume());
        let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
        for &[a, b, c] in m.triangles() {
            for e in [(a, b), (b, c), (c, a)] {
                *edges.entry(e).or_default() += 1;
            }
        }
        assert!(edges.iter().all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1)));
    }

    #[test]
    fn only_the_largest_piece_is_kept() {
        let two = |p: &Point3<f64>| {
            let a = (p - Point3::new(-0.5, 0.0, 0.0)).norm() - 0.3;
            let b = (p - Point3::new(0.5, 0.0, 0.0)).norm() - 0.2;
            a.min(b)
        };
        let m = mesh_zero_set(two, Point3::new(-0.8, -0.3, -0.3), Point3::new(0.7, 0.3, 0.3), 0.03).unwrap();
        assert!(m.vertices().iter().all(|v| v.x < 0.0));
    }
}
