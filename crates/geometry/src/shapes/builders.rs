//! Mesh building blocks: ring grids (parametric surfaces, surfaces of
//! revolution, swept tubes), polygon extrusion with ear-clipping
//! triangulation.
//!
//! Every builder returns a closed, outward-wound mesh: each edge is shared by
//! exactly two triangles that traverse it in opposite directions, and face
//! normals `(b - a) x (c - a)` point out of the solid.

use std::f64::consts::TAU;

use nalgebra::{Point2, Point3, Vector3};

use crate::error::{GeometryError, Result};
use crate::mesh::Mesh;

/// How the rows of a [`ring_grid`] are closed off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RowClosure {
    /// The last row connects back to the first (a torus-like surface).
    Periodic,
    /// The first and last rows are closed by fans to these two points (the
    /// "poles"), as at the ends of a sphere or the caps of a swept tube.
    Poles(Point3<f64>, Point3<f64>),
}

/// A closed mesh from `rows` of `ring_len` points each, every row a closed
/// loop. Point `(row, k)` is `rows[row * ring_len + k]`.
///
/// Orientation contract: with `u` the direction along a ring (increasing `k`)
/// and `v` the direction across rows (increasing `row`), `u x v` must point
/// outward. With [`RowClosure::Poles`] the first pole precedes row 0 and the
/// second follows the last row. Fails on fewer than 3 points per ring, no
/// rows, or too many vertices for `u32` indices.
pub fn ring_grid(ring_len: usize, rows: Vec<Point3<f64>>, closure: RowClosure) -> Result<Mesh> {
    if ring_len < 3 || rows.is_empty() || !rows.len().is_multiple_of(ring_len) {
        return Err(GeometryError::invalid(format!(
            "ring grid needs rings of at least 3 points and a whole number of rows, got {} points for \
             rings of {ring_len}",
            rows.len()
        )));
    }
    let n_rows = rows.len() / ring_len;
    if n_rows < 2 && closure == RowClosure::Periodic {
        return Err(GeometryError::invalid("a periodic ring grid needs at least 2 rows"));
    }
    let total = rows.len() + 2;
    if u32::try_from(total).is_err() {
        return Err(GeometryError::invalid(format!("ring grid too large ({total} vertices)")));
    }
    let idx = |row: usize, k: usize| (row * ring_len + k % ring_len) as u32;
    let mut triangles = Vec::with_capacity(2 * rows.len() + 2 * ring_len);
    let bands = if closure == RowClosure::Periodic { n_rows } else { n_rows - 1 };
    for row in 0..bands {
        let next = (row + 1) % n_rows;
        for k in 0..ring_len {
            let (a, b) = (idx(row, k), idx(row, k + 1));
            let (c, d) = (idx(next, k + 1), idx(next, k));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let mut vertices = rows;
    if let RowClosure::Poles(first, last) = closure {
        let (p0, p1) = (vertices.len() as u32, vertices.len() as u32 + 1);
        vertices.push(first);
        vertices.push(last);
        for k in 0..ring_len {
            triangles.push([p0, idx(0, k + 1), idx(0, k)]);
            triangles.push([p1, idx(n_rows - 1, k), idx(n_rows - 1, k + 1)]);
        }
    }
    Mesh::new(vertices, triangles)
}

/// A generic parametric surface `f(u, v)`, `u` in `[0, 1)` periodic around
/// (`segments` samples), `v` in `[0, 1]` from pole to pole (`rings + 1`
/// samples: the two poles `f(0, 0)` and `f(0, 1)` plus `rings - 1` interior
/// rows). `df/du x df/dv` must point outward.
pub fn parametric_with_poles(
    segments: usize,
    rings: usize,
    f: impl Fn(f64, f64) -> Point3<f64>,
) -> Result<Mesh> {
    check_resolution("segments", segments, 3)?;
    check_resolution("rings", rings, 2)?;
    let mut rows = Vec::with_capacity(segments * (rings - 1));
    for r in 1..rings {
        let v = r as f64 / rings as f64;
        rows.extend((0..segments).map(|k| f(k as f64 / segments as f64, v)));
    }
    ring_grid(segments, rows, RowClosure::Poles(f(0.0, 0.0), f(0.0, 1.0)))
}

/// A doubly periodic parametric surface `f(u, v)`, `u, v` in `[0, 1)`
/// (`segments` x `rings` samples), such as a torus. `df/du x df/dv` must point
/// outward.
pub fn parametric_periodic(
    segments: usize,
    rings: usize,
    f: impl Fn(f64, f64) -> Point3<f64>,
) -> Result<Mesh> {
    check_resolution("segments", segments, 3)?;
    check_resolution("rings", rings, 3)?;
    let mut rows = Vec::with_capacity(segments * rings);
    for r in 0..rings {
        let v = r as f64 / rings as f64;
        rows.extend((0..segments).map(|k| f(k as f64 / segments as f64, v)));
    }
    ring_grid(segments, rows, RowClosure::Periodic)
}

/// The solid of revolution of a profile `(r, z)` about the z axis with
/// `segments` steps around. The profile runs from the axis at the bottom,
/// along the outside of the solid, back to the axis at the top: its first
/// and last points have `r = 0`, every other point `r > 0`.
///
/// ```
/// use dexplan_geometry::shapes::revolve;
/// // A cone of radius 1 and height 1.
/// let cone = revolve(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)], 64).unwrap();
/// let exact = std::f64::consts::PI / 3.0;
/// assert!((cone.signed_volume() - exact).abs() < 0.01 * exact);
/// ```
pub fn revolve(profile: &[(f64, f64)], segments: usize) -> Result<Mesh> {
    check_resolution("segments", segments, 3)?;
    if profile.len() < 3 {
        return Err(GeometryError::invalid(format!(
            "a revolved profile needs at least 3 points, got {}",
            profile.len()
        )));
    }
    if let Some(i) = profile.iter().position(|(r, z)| !r.is_finite() || !z.is_finite()) {
        return Err(GeometryError::invalid(format!("revolved profile point {i} is not finite")));
    }
    // Consecutive repeated points (e.g. a cap as wide as the neck) would give
    // zero-area bands; drop them.
    let mut profile = profile.to_vec();
    profile.dedup();
    if profile.len() < 3 {
        return Err(GeometryError::invalid("a revolved profile needs at least 3 distinct points"));
    }
    let last = profile.len() - 1;
    if profile[0].0 != 0.0 || profile[last].0 != 0.0 {
        return Err(GeometryError::invalid("a revolved profile must start and end on the axis (r = 0)"));
    }
    if let Some(i) = (1..last).find(|&i| profile[i].0 <= 0.0) {
        return Err(GeometryError::invalid(format!(
            "revolved profile point {i} has r = {} but interior points need r > 0",
            profile[i].0
        )));
    }
    let mut rows = Vec::with_capacity(segments * (profile.len() - 2));
    for &(r, z) in &profile[1..last] {
        rows.extend((0..segments).map(|k| {
            let a = TAU * k as f64 / segments as f64;
            Point3::new(r * a.cos(), r * a.sin(), z)
        }));
    }
    let poles =
        RowClosure::Poles(Point3::new(0.0, 0.0, profile[0].1), Point3::new(0.0, 0.0, profile[last].1));
    ring_grid(segments, rows, poles)
}

/// A circular tube of radius `radius` swept along the polyline `path`
/// (at least 2 points, no zero-length steps), with flat end caps. The tube
/// cross-sections are perpendicular to the averaged path tangent; the frame
/// is propagated along the path by parallel transport, so it does not twist.
pub fn swept_tube(path: &[Point3<f64>], radius: f64, segments: usize) -> Result<Mesh> {
    check_resolution("segments", segments, 3)?;
    if path.len() < 2 || !(radius > 0.0 && radius.is_finite()) {
        return Err(GeometryError::invalid("a swept tube needs 2 or more path points and a positive radius"));
    }
    let steps: Vec<Vector3<f64>> = path.windows(2).map(|w| w[1] - w[0]).collect();
    if steps.iter().any(|s| s.norm() == 0.0 || !s.norm().is_finite()) {
        return Err(GeometryError::invalid("a swept tube path has a repeated point"));
    }
    let tangent = |i: usize| -> Vector3<f64> {
        let prev = steps[i.saturating_sub(1)].normalize();
        let next = steps[i.min(steps.len() - 1)].normalize();
        let t = prev + next;
        if t.norm() > 1e-9 { t.normalize() } else { next }
    };
    // Initial normal: any unit vector perpendicular to the first tangent.
    let t0 = tangent(0);
    let helper = if t0.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let mut normal = t0.cross(&helper).normalize();
    let mut prev_t = t0;
    let mut rows = Vec::with_capacity(segments * path.len());
    for (i, c) in path.iter().enumerate() {
        let t = tangent(i);
        // Parallel transport: remove the component along the new tangent.
        normal = (normal - t * normal.dot(&t)).try_normalize(1e-12).unwrap_or_else(|| prev_t.cross(&t));
        prev_t = t;
        let binormal = t.cross(&normal);
        // u runs from `normal` towards `binormal`, v along the tangent;
        // binormal x tangent = normal, so u x v points outward.
        rows.extend((0..segments).map(|k| {
            let a = TAU * k as f64 / segments as f64;
            c + (normal * a.cos() + binormal * a.sin()) * radius
        }));
    }
    ring_grid(segments, rows, RowClosure::Poles(path[0], path[path.len() - 1]))
}

/// Twice the signed area of a polygon (positive when counter-clockwise).
fn twice_area(polygon: &[Point2<f64>]) -> f64 {
    let n = polygon.len();
    (0..n).map(|i| polygon[i].coords.perp(&polygon[(i + 1) % n].coords)).sum()
}

/// Triangulates a simple polygon (counter-clockwise, concave allowed, no
/// holes) by ear clipping. Returns index triples, counter-clockwise.
///
/// ```
/// use dexplan_geometry::shapes::triangulate_polygon;
/// use nalgebra::Point2;
/// let l = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)];
/// let poly: Vec<_> = l.iter().map(|&(x, y)| Point2::new(x, y)).collect();
/// assert_eq!(triangulate_polygon(&poly).unwrap().len(), 4);
/// ```
pub fn triangulate_polygon(polygon: &[Point2<f64>]) -> Result<Vec<[u32; 3]>> {
    let n = polygon.len();
    if n < 3 {
        return Err(GeometryError::invalid(format!("a polygon needs at least 3 vertices, got {n}")));
    }
    if polygon.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
        return Err(GeometryError::invalid("polygon has a non-finite vertex"));
    }
    if twice_area(polygon) <= 0.0 {
        return Err(GeometryError::invalid("polygon must be counter-clockwise with positive area"));
    }
    let cross = |a: usize, b: usize, c: usize| (polygon[b] - polygon[a]).perp(&(polygon[c] - polygon[a]));
    let mut remaining: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(n - 2);
    while remaining.len() > 3 {
        let m = remaining.len();
        let ear = (0..m).find(|&i| {
            let (a, b, c) = (remaining[(i + m - 1) % m], remaining[i], remaining[(i + 1) % m]);
            if cross(a, b, c) <= 0.0 {
                return false;
            }
            // No other remaining vertex inside or on the candidate ear.
            remaining.iter().all(|&p| {
                p == a
                    || p == b
                    || p == c
                    || polygon[p] == polygon[a]
                    || polygon[p] == polygon[b]
                    || polygon[p] == polygon[c]
                    || cross(a, b, p) < 0.0
                    || cross(b, c, p) < 0.0
                    || cross(c, a, p) < 0.0
            })
        });
        let Some(i) = ear else {
            return Err(GeometryError::invalid(
                "polygon could not be triangulated (self-intersecting or degenerate)",
            ));
        };
        let (a, b, c) = (remaining[(i + m - 1) % m], remaining[i], remaining[(i + 1) % m]);
        out.push([a as u32, b as u32, c as u32]);
        remaining.remove(i);
    }
    out.push([remaining[0] as u32, remaining[1] as u32, remaining[2] as u32]);
    Ok(out)
}

/// The prism of a simple counter-clockwise polygon (in the xy plane)
/// extruded from `z = 0` to `z = height`. Concave polygons (L, U, cross,
/// star) are triangulated by ear clipping.
///
/// ```
/// use dexplan_geometry::shapes::extrude;
/// use nalgebra::Point2;
/// let square = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(1.0, 1.0), Point2::new(0.0, 1.0)];
/// let cube = extrude(&square, 1.0).unwrap();
/// assert!((cube.signed_volume() - 1.0).abs() < 1e-12);
/// ```
pub fn extrude(polygon: &[Point2<f64>], height: f64) -> Result<Mesh> {
    if !(height > 0.0 && height.is_finite()) {
        return Err(GeometryError::invalid(format!("extrusion height must be positive, got {height}")));
    }
    let cap = triangulate_polygon(polygon)?;
    let n = polygon.len() as u32;
    let mut vertices: Vec<Point3<f64>> = polygon.iter().map(|p| Point3::new(p.x, p.y, 0.0)).collect();
    vertices.extend(polygon.iter().map(|p| Point3::new(p.x, p.y, height)));
    let mut triangles = Vec::with_capacity(2 * cap.len() + 2 * n as usize);
    for &[a, b, c] in &cap {
        triangles.push([a, c, b]);
        triangles.push([a + n, b + n, c + n]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, j, j + n]);
        triangles.push([i, j + n, i + n]);
    }
    Mesh::new(vertices, triangles)
}

/// Fails unless `value` is in `[min, MAX_RESOLUTION]`.
pub(crate) fn check_resolution(name: &str, value: usize, min: usize) -> Result<()> {
    if value < min || value > MAX_RESOLUTION {
        return Err(GeometryError::invalid(format!(
            "{name} must be between {min} and {MAX_RESOLUTION}, got {value}"
        )));
    }
    Ok(())
}

/// Largest resolution parameter (segments, rings) accepted by the builders.
pub const MAX_RESOLUTION: usize = 1024;

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn ear_clipping_covers_concave_area() {
        let u =
            [(0.0, 0.0), (3.0, 0.0), (3.0, 3.0), (2.0, 3.0), (2.0, 1.0), (1.0, 1.0), (1.0, 3.0), (0.0, 3.0)];
        let poly: Vec<_> = u.iter().map(|&(x, y)| Point2::new(x, y)).collect();
        let tris = triangulate_polygon(&poly).unwrap();
        assert_eq!(tris.len(), poly.len() - 2);
        let area: f64 = tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| poly[i as usize]);
                0.5 * (b - a).perp(&(c - a))
            })
            .inspect(|a| assert!(*a > 0.0))
            .sum();
        assert!((area - 7.0).abs() < 1e-12);
    }

    #[test]
    fn clockwise_or_degenerate_polygons_are_rejected() {
        let cw: Vec<_> =
            [(0.0, 0.0), (0.0, 1.0), (1.0, 1.0)].iter().map(|&(x, y)| Point2::new(x, y)).collect();
        assert!(triangulate_polygon(&cw).is_err());
        assert!(extrude(&cw, 1.0).is_err());
        let line: Vec<_> =
            [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)].iter().map(|&(x, y)| Point2::new(x, y)).collect();
        assert!(triangulate_polygon(&line).is_err());
    }

    #[test]
    fn swept_tube_volume_is_area_times_length() {
        let path: Vec<_> = (0..=10).map(|i| Point3::new(0.0, 0.0, i as f64 * 0.1)).collect();
        let tube = swept_tube(&path, 0.1, 64).unwrap();
        let area = 0.5 * 64.0 * 0.01 * (TAU / 64.0).sin();
        assert!((tube.signed_volume() - area).abs() < 1e-9, "{}", tube.signed_volume());
        // A quarter-circle arc of radius 1: Pappus gives pi r^2 * (pi/2) R.
        let arc: Vec<_> =
            (0..=90).map(|i| (i as f64).to_radians()).map(|a| Point3::new(a.cos(), 0.0, a.sin())).collect();
        let bent = swept_tube(&arc, 0.1, 64).unwrap();
        let exact = PI * 0.01 * PI / 2.0;
        assert!((bent.signed_volume() - exact).abs() < 0.01 * exact, "{}", bent.signed_volume());
    }

    #[test]
    fn revolve_rejects_bad_profiles() {
        assert!(revolve(&[(0.1, 0.0), (1.0, 0.0), (0.0, 1.0)], 8).is_err());
        assert!(revolve(&[(0.0, 0.0), (0.0, 0.5), (0.0, 1.0)], 8).is_err());
        assert!(revolve(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)], 2).is_err());
        assert!(revolve(&[(0.0, 0.0), (f64::NAN, 0.0), (0.0, 1.0)], 8).is_err());
    }
}
