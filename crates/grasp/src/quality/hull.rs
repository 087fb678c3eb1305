//! 6-D convex hulls of wrench sets (the grasp wrench space, thesis ch. 6 "GWS").
//!
//! The hull is computed by the specialised 6-D Quickhull of [`super::hull6`]
//! (with its joggled retry on degenerate input). Every facet is a 5-simplex with
//! an outward unit normal `a` and offset `b` (`a . x + b = 0` on the facet, `< 0`
//! inside). Before the hull runs, the affine rank of the input is checked from
//! the eigenvalues of its centred 6x6 scatter matrix: a set spanning fewer than 6
//! dimensions (one contact, collinear or coplanar contacts without torsion, zero
//! friction, ...) has no interior, so it is reported as flat (`None`): epsilon 0,
//! volume 0, no force closure. The same holds for the rare sets that pass the
//! rank test but are thinner than `1e-10 S` in some direction (`S` the largest
//! coordinate sum; [`Hull6Status::Flat`]) or defeat every joggle
//! ([`Hull6Status::Failed`], never seen): no force closure is claimed that the
//! hull cannot certify.
//!
//! With the cargo feature `qhull` (off by default: it needs libclang to build),
//! [`WrenchHull::qhull`] computes the same hull with Qhull (Barber, Dobkin &
//! Huhdanpaa 1996) as a test reference.

use nalgebra::{Matrix6, SymmetricEigen, Vector6};

use super::hull6::{Hull6, Hull6Status};

/// Relative eigenvalue threshold of the centred scatter below which the wrench
/// set counts as lower-dimensional (`lambda_min <= FLAT_TOL * lambda_max`).
pub const FLAT_TOL: f64 = 1e-12;

/// One hull facet: outward unit normal and offset (`normal . x + offset = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullFacet {
    /// Outward unit normal.
    pub normal: [f64; 6],
    /// Offset; the origin's signed distance to the facet plane is `offset`
    /// (negative when the origin is on the inner side).
    pub offset: f64,
}

/// A full-dimensional convex hull of a 6-D point set.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchHull {
    facets: Vec<HullFacet>,
    /// Six input-point indices per (simplicial) facet.
    facet_vertices: Vec<u32>,
    /// Input-point indices of the hull vertices, ascending.
    vertices: Vec<usize>,
    joggled: bool,
    volume: f64,
}

/// Affine-rank test: true if `points` span all 6 dimensions (see [`FLAT_TOL`]).
pub fn is_full_dimensional(points: &[[f64; 6]]) -> bool {
    if points.len() < 7 {
        return false;
    }
    let mut mean = Vector6::zeros();
    for p in points {
        mean += Vector6::from_column_slice(p);
    }
    mean /= points.len() as f64;
    let mut scatter = Matrix6::zeros();
    for p in points {
        let d = Vector6::from_column_slice(p) - mean;
        scatter.syger(1.0, &d, &d, 1.0);
    }
    if !scatter.iter().all(|v| v.is_finite()) {
        return false;
    }
    let eig = SymmetricEigen::new(scatter).eigenvalues;
    let (lo, hi) = eig.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    hi > 0.0 && lo > FLAT_TOL * hi
}

impl WrenchHull {
    /// Hull of `points`, or `None` when they have no interior (see the module
    /// docs); see [`WrenchHull::build_with`] to reuse buffers.
    pub fn build(points: &[[f64; 6]]) -> Option<WrenchHull> {
        Self::build_with(points, &mut Hull6::new())
    }

    /// [`WrenchHull::build`] with a caller-owned workspace.
    pub fn build_with(points: &[[f64; 6]], ws: &mut Hull6) -> Option<WrenchHull> {
        let h = summarize(points, ws)?;
        let mut facets = Vec::with_capacity(h.num_facets());
        let mut facet_vertices = Vec::with_capacity(6 * h.num_facets());
        for (normal, offset, v) in h.facets() {
            facets.push(HullFacet { normal: *normal, offset });
            facet_vertices.extend_from_slice(v);
        }
        let vertices = (0..points.len()).filter(|&i| h.is_vertex(i)).collect();
        Some(WrenchHull { facets, facet_vertices, vertices, joggled: h.joggle() > 0.0, volume: h.volume() })
    }

    /// The facets.
    pub fn facets(&self) -> &[HullFacet] {
        &self.facets
    }

    /// Six input-point indices per facet (`u32::MAX` for a non-simplicial Qhull facet).
    pub fn facet_vertices(&self) -> &[u32] {
        &self.facet_vertices
    }

    /// Input-point indices of the hull vertices (ascending).
    pub fn vertices(&self) -> &[usize] {
        &self.vertices
    }

    /// True if the hull had to be computed from joggled input ([`Hull6::joggle`],
    /// or Qhull's `QJ`); offsets are then within about `1e-11 S` of the exact ones.
    pub fn joggled(&self) -> bool {
        self.joggled
    }

    /// Largest signed facet offset: the negated distance from the origin to the
    /// boundary when the origin is inside (negative), positive when it is outside.
    pub fn max_offset(&self) -> f64 {
        self.facets.iter().map(|f| f.offset).fold(f64::NEG_INFINITY, f64::max)
    }

    /// True if the origin is inside with margin: every facet offset `< -tol`.
    pub fn contains_origin(&self, tol: f64) -> bool {
        self.max_offset() < -tol
    }

    /// Distance from the origin to the hull boundary if the origin is inside
    /// (`min_f -offset_f`), else 0 (the Ferrari-Canny epsilon of the hull).
    pub fn origin_depth(&self) -> f64 {
        (-self.max_offset()).max(0.0)
    }

    /// 6-D volume of the hull.
    pub fn volume(&self) -> f64 {
        self.volume
    }
}

#[cfg(feature = "qhull")]
mod reference {
    use nalgebra::{Matrix6, Vector6};
    use qhull::Qh;

    use super::{HullFacet, WrenchHull, is_full_dimensional};

    impl WrenchHull {
        /// Hull of `points` computed by Qhull (`Qt`, retried with `QJ` on a precision
        /// error): the test reference of [`WrenchHull::build`] (feature `qhull`).
        pub fn qhull(points: &[[f64; 6]]) -> Option<WrenchHull> {
            if !is_full_dimensional(points) {
                return None;
            }
            let mut coords: Vec<f64> = points.iter().flatten().copied().collect();
            if let Some(h) = run_qhull(&mut coords, points, "Qt", false) {
                return Some(h);
            }
            coords.clear();
            coords.extend(points.iter().flatten());
            run_qhull(&mut coords, points, "QJ", true)
        }
    }

    fn run_qhull(coords: &mut [f64], points: &[[f64; 6]], option: &str, joggled: bool) -> Option<WrenchHull> {
        let builder = Qh::builder().capture_stderr(true).capture_stdout(false).qhull_args([option]).ok()?;
        let num_points = coords.len() / 6;
        let qh = builder.build(6, coords).ok()?;
        let mut facets = Vec::with_capacity(qh.num_facets());
        let mut facet_vertices = Vec::with_capacity(6 * qh.num_facets());
        let mut is_vertex = vec![false; num_points];
        for f in qh.facets() {
            let normal = f.normal()?;
            let offset = f.offset();
            if normal.len() != 6 || !offset.is_finite() || !normal.iter().all(|v| v.is_finite()) {
                return None;
            }
            let mut n = [0.0; 6];
            n.copy_from_slice(normal);
            facets.push(HullFacet { normal: n, offset });
            let verts = f.vertices()?;
            let mut count = 0;
            for v in verts.iter() {
                let idx = v.index(&qh)?;
                *is_vertex.get_mut(idx)? = true;
                facet_vertices.push(idx as u32);
                count += 1;
            }
            if count != 6 {
                // Not simplicial (should not happen with Qt/QJ): keep the plane but
                // drop its vertices from the volume computation.
                facet_vertices.truncate(facet_vertices.len() - count);
                facet_vertices.extend([u32::MAX; 6]);
            }
        }
        if facets.is_empty() {
            return None;
        }
        let vertices: Vec<usize> =
            is_vertex.iter().enumerate().filter_map(|(i, &b)| b.then_some(i)).collect();
        let volume = simplex_volume(points, &facet_vertices, &vertices);
        Some(WrenchHull { facets, facet_vertices, vertices, joggled, volume })
    }

    /// `sum |det(v_1 - c, ..., v_6 - c)| / 6!` over the simplicial facets, with `c`
    /// the centroid of the hull vertices.
    fn simplex_volume(points: &[[f64; 6]], facet_vertices: &[u32], vertices: &[usize]) -> f64 {
        let mut c = Vector6::zeros();
        for &i in vertices {
            c += Vector6::from_column_slice(&points[i]);
        }
        c /= vertices.len().max(1) as f64;
        let mut total = 0.0;
        for simplex in facet_vertices.chunks_exact(6) {
            if simplex[0] == u32::MAX {
                continue;
            }
            let m = Matrix6::from_fn(|r, k| points[simplex[k] as usize][r] - c[r]);
            total += m.determinant().abs();
        }
        total / 720.0
    }
}

/// The hull of `points` without materialising its facets: `None` when it has no
/// interior (see the module docs), else the built [`Hull6`] workspace.
/// Allocation-free once `ws` has grown.
pub fn summarize<'a>(points: &[[f64; 6]], ws: &'a mut Hull6) -> Option<&'a Hull6> {
    summarize_impl(points, ws, true)
}

/// [`summarize`] for [`Hull6::max_offset`] only (see [`Hull6::build_depth_only`]):
/// volume and vertices of the result are not meaningful.
pub fn summarize_depth<'a>(points: &[[f64; 6]], ws: &'a mut Hull6) -> Option<&'a Hull6> {
    summarize_impl(points, ws, false)
}

fn summarize_impl<'a>(points: &[[f64; 6]], ws: &'a mut Hull6, full: bool) -> Option<&'a Hull6> {
    if !is_full_dimensional(points) {
        return None;
    }
    let status = if full { ws.build(points) } else { ws.build_depth_only(points) };
    (status == Hull6Status::Full).then_some(&*ws)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cross_polytope(scale: f64) -> Vec<[f64; 6]> {
        crate::quality::signed_axes(6, scale)
    }

    #[test]
    fn cross_polytope_depth_and_volume() {
        // Facets of the cross-polytope |x|_1 <= s are at distance s / sqrt(6);
        // its volume is 2^6 s^6 / 6!.
        let pts = cross_polytope(2.0);
        let hull = WrenchHull::build(&pts).unwrap();
        assert!((hull.origin_depth() - 2.0 / 6f64.sqrt()).abs() < 1e-12);
        assert!((hull.volume() - 64.0 * 64.0 / 720.0).abs() < 1e-9);
        assert_eq!(hull.vertices().len(), 12);
        assert_eq!(hull.facets().len(), 64);
    }

    #[test]
    fn shifted_hull_excludes_origin() {
        let pts: Vec<[f64; 6]> = cross_polytope(1.0)
            .into_iter()
            .map(|mut p| {
                p[0] += 3.0;
                p
            })
            .collect();
        let hull = WrenchHull::build(&pts).unwrap();
        assert!(!hull.contains_origin(0.0));
        assert_eq!(hull.origin_depth(), 0.0);
    }

    #[test]
    fn flat_input_is_none() {
        let mut pts = cross_polytope(1.0);
        for p in &mut pts {
            p[5] = 0.0;
        }
        assert!(WrenchHull::build(&pts).is_none());
        assert!(WrenchHull::build(&[]).is_none());
        assert!(WrenchHull::build(&[[f64::NAN; 6]; 8]).is_none());
    }
}
