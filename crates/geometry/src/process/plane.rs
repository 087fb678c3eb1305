//! Plane (table) segmentation by RANSAC with least-squares refinement.
//!
//! Hypotheses are planes through three random distinct points; each is scored
//! by its number of inliers (points within `distance_threshold`). Hypotheses
//! are drawn in blocks of [`BLOCK`] evaluated in parallel, hypothesis `j`
//! using its own seeded stream ([`rng_for_item`](crate::random::rng_for_item)),
//! so the result is the same at any thread count. After each block the number
//! of hypotheses needed to draw an all-inlier sample with probability
//! `confidence` is updated from the best inlier ratio `w` (`log(1 - p) /
//! log(1 - w^3)`) and sampling stops once it is reached (or at
//! `max_iterations`). The best plane is refined by a total-least-squares fit
//! (centroid + smallest covariance eigenvector) to its inliers, inliers are
//! recomputed and the fit repeated once. Used to remove the support surface
//! before grasp planning in clutter (thesis ch. 6).

use nalgebra::{Point3, Vector3};
use rand::RngExt;
use rayon::prelude::*;

use super::{check_k, check_positive, pca_normal};
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};
use crate::random::rng_for_item;

/// Hypotheses evaluated per parallel block.
pub const BLOCK: usize = 64;

/// A plane `normal . p + offset = 0` with unit `normal`.
///
/// The normal's sign is fixed so that its z component is positive (a table's
/// normal points up); if z is zero, x, then y, decides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal.
    pub normal: Vector3<f64>,
    /// Offset: `-normal . p0` for any point `p0` on the plane (m).
    pub offset: f64,
}

impl Plane {
    /// The plane through `point` with (not necessarily unit, non-zero) `normal`, canonically signed.
    pub fn from_point_normal(point: &Point3<f64>, normal: &Vector3<f64>) -> Option<Self> {
        let len = normal.norm();
        if !(len.is_finite() && len > 0.0) {
            return None;
        }
        let mut n = normal / len;
        let key = if n.z != 0.0 {
            n.z
        } else if n.x != 0.0 {
            n.x
        } else {
            n.y
        };
        if key < 0.0 {
            n = -n;
        }
        Some(Self { normal: n, offset: -n.dot(&point.coords) })
    }

    /// Signed distance of `p` (positive on the normal's side).
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&p.coords) + self.offset
    }
}

/// RANSAC parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RansacSettings {
    /// Maximum point-plane distance of an inlier (m).
    pub distance_threshold: f64,
    /// Upper bound on hypotheses drawn.
    pub max_iterations: usize,
    /// Probability of having drawn at least one all-inlier sample at which to stop early, in (0, 1).
    pub confidence: f64,
    /// Seed of the hypothesis streams.
    pub seed: u64,
}

impl Default for RansacSettings {
    /// 5 mm threshold, 1000 iterations, 0.999 confidence, seed 0.
    fn default() -> Self {
        Self { distance_threshold: 0.005, max_iterations: 1000, confidence: 0.999, seed: 0 }
    }
}

/// Result of [`segment_plane`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneSegmentation {
    /// The refined plane.
    pub plane: Plane,
    /// Indices of the points within the threshold of `plane` (increasing).
    pub inliers: Vec<usize>,
    /// Indices of the other points (increasing).
    pub outliers: Vec<usize>,
    /// The inlier points (e.g. the table).
    pub plane_cloud: PointCloud,
    /// The remaining points (e.g. the objects on the table).
    pub rest: PointCloud,
    /// Hypotheses drawn.
    pub iterations: usize,
}

/// Finds the dominant plane of `cloud`; see the module documentation.
///
/// Fails on fewer than 3 points, invalid settings, or when every sample was
/// degenerate (all points collinear or coincident).
///
/// ```
/// use dexplan_geometry::PointCloud;
/// use dexplan_geometry::process::{segment_plane, RansacSettings};
/// use nalgebra::Point3;
/// let mut pts: Vec<_> = (0..400).map(|i| Point3::new((i % 20) as f64 * 0.05, (i / 20) as f64 * 0.05, 0.3)).collect();
/// pts.push(Point3::new(0.5, 0.5, 0.8));
/// let seg = segment_plane(&PointCloud::new(pts).unwrap(), &RansacSettings::default()).unwrap();
/// assert!((seg.plane.normal.z - 1.0).abs() < 1e-9 && (seg.plane.offset + 0.3).abs() < 1e-9);
/// assert_eq!(seg.outliers, vec![400]);
/// ```
pub fn segment_plane(cloud: &PointCloud, settings: &RansacSettings) -> Result<PlaneSegmentation> {
    check_positive("RANSAC distance_threshold", settings.distance_threshold)?;
    check_k("RANSAC max_iterations", settings.max_iterations)?;
    if !(settings.confidence > 0.0 && settings.confidence < 1.0) {
        return Err(GeometryError::invalid(format!(
            "RANSAC confidence must be in (0, 1), got {}",
            settings.confidence
        )));
    }
    let points = cloud.points();
    let n = points.len();
    if n < 3 {
        return Err(GeometryError::invalid(format!("plane segmentation needs at least 3 points, got {n}")));
    }
    let threshold = settings.distance_threshold;
    let mut best: Option<(usize, Plane)> = None;
    let mut needed = settings.max_iterations;
    let mut drawn = 0usize;
    while drawn < needed.min(settings.max_iterations) {
        let block_end = (drawn + BLOCK).min(settings.max_iterations);
        let block_best = (drawn..block_end)
            .into_par_iter()
            .filter_map(|j| {
                let plane = hypothesis(points, settings.seed, j as u64)?;
                Some((count_inliers(points, &plane, threshold), j, plane))
            })
            // Most inliers; ties to the lowest hypothesis index.
            .reduce_with(|a, b| if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a });
        drawn = block_end;
        if let Some((count, _, plane)) = block_best
            && best.is_none_or(|(c, _)| count > c)
        {
            best = Some((count, plane));
            let w = count as f64 / n as f64;
            needed = required_iterations(w, settings.confidence).min(settings.max_iterations);
        }
    }
    let (_, mut plane) = best.ok_or_else(|| {
        GeometryError::invalid(format!(
            "plane segmentation found no valid plane in {drawn} samples: the {n} points are collinear or coincident"
        ))
    })?;
    for _ in 0..2 {
        let inliers = inlier_indices(points, &plane, threshold);
        if inliers.len() < 3 {
            break;
        }
        let c = inliers.iter().fold(Vector3::zeros(), |a, &i| a + points[i].coords) / inliers.len() as f64;
        let normal = pca_normal(points, inliers.iter().copied());
        match Plane::from_point_normal(&Point3::from(c), &normal) {
            Some(refined) => plane = refined,
            None => break,
        }
    }
    let inliers = inlier_indices(points, &plane, threshold);
    let outliers: Vec<usize> = {
        let mut is_in = vec![false; n];
        inliers.iter().for_each(|&i| is_in[i] = true);
        (0..n).filter(|&i| !is_in[i]).collect()
    };
    Ok(PlaneSegmentation {
        plane,
        plane_cloud: cloud.select(&inliers)?,
        rest: cloud.select(&outliers)?,
        inliers,
        outliers,
        iterations: drawn,
    })
}

/// Hypotheses needed to draw an all-inlier triple with probability `p` at inlier ratio `w`.
fn required_iterations(w: f64, p: f64) -> usize {
    let w3 = w.powi(3);
    if w3 >= 1.0 - 1e-12 {
        return 1;
    }
    if w3 <= 0.0 {
        return usize::MAX;
    }
    let k = (1.0 - p).ln() / (1.0 - w3).ln();
    if k.is_finite() { k.ceil().max(1.0) as usize } else { usize::MAX }
}

/// Plane through three random distinct points of hypothesis `j`; `None` if degenerate.
fn hypothesis(points: &[Point3<f64>], seed: u64, j: u64) -> Option<Plane> {
    let mut rng = rng_for_item(seed, j);
    let n = points.len();
    let a = rng.random_range(0..n);
    let mut b = rng.random_range(0..n - 1);
    if b >= a {
        b += 1;
    }
    let mut c = rng.random_range(0..n - 2);
    for lower in [a.min(b), a.max(b)] {
        if c >= lower {
            c += 1;
        }
    }
    let (pa, pb, pc) = (points[a], points[b], points[c]);
    let cross = (pb - pa).cross(&(pc - pa));
    let scale = (pb - pa).norm_squared().max((pc - pa).norm_squared());
    let area2 = cross.norm_squared();
    if area2.is_nan() || area2 <= 1e-20 * scale * scale {
        return None;
    }
    Plane::from_point_normal(&pa, &cross)
}

fn count_inliers(points: &[Point3<f64>], plane: &Plane, threshold: f64) -> usize {
    points.iter().filter(|p| plane.signed_distance(p).abs() <= threshold).count()
}

fn inlier_indices(points: &[Point3<f64>], plane: &Plane, threshold: f64) -> Vec<usize> {
    (0..points.len()).filter(|&i| plane.signed_distance(&points[i]).abs() <= threshold).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_and_degenerate_input() {
        let two = PointCloud::new(vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0)]).unwrap();
        let err = segment_plane(&two, &RansacSettings::default()).unwrap_err();
        assert!(err.to_string().contains("at least 3 points"), "{err}");
        let line = PointCloud::new((0..10).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect()).unwrap();
        let err = segment_plane(&line, &RansacSettings::default()).unwrap_err();
        assert!(err.to_string().contains("collinear"), "{err}");
        let c = PointCloud::new(vec![Point3::origin(); 3]).unwrap();
        for bad in [
            RansacSettings { distance_threshold: 0.0, ..Default::default() },
            RansacSettings { max_iterations: 0, ..Default::default() },
            RansacSettings { confidence: 1.0, ..Default::default() },
        ] {
            assert!(segment_plane(&c, &bad).is_err());
        }
    }

    #[test]
    fn hypotheses_use_distinct_points() {
        let pts: Vec<_> = (0..3).map(|i| Point3::new(i as f64, (i * i) as f64, 0.0)).collect();
        for j in 0..50 {
            // With exactly 3 non-collinear points every hypothesis must be valid.
            assert!(hypothesis(&pts, 7, j).is_some());
        }
        assert_eq!(required_iterations(1.0, 0.99), 1);
        assert_eq!(required_iterations(0.5, 0.99), 35);
    }
}
