//! k-means clustering with k-means++ seeding.
//!
//! Seeding (k-means++): the first centre is a uniformly random point; each
//! further centre is a point drawn with probability proportional to its squared
//! distance `D(x)^2` to the nearest centre chosen so far. When every point
//! already coincides with a centre (fewer distinct points than `k`), the
//! lowest-index point not yet used as a centre is taken.
//!
//! Lloyd iterations then alternate assignment (each point to its nearest
//! centre, ties to the lower centre index; parallel over points) and update
//! (each centre to the mean of its points, summed in index order; an empty
//! cluster keeps its centre) until no label changes, the largest centre shift
//! is at most `tolerance`, or `max_iterations` is reached.
//!
//! [`kmeans`] clusters a [`PointCloud`] (guided sampling, thesis ch. 2; scene
//! splitting); [`kmeans_points`] is the same algorithm on a plain point slice,
//! used by the `Q_gsp` contact extraction of `dexplan-grasp` (thesis ch. 6,
//! "extracting the center points and the average normals by K-means"). Small
//! inputs (fewer than [`PARALLEL_MIN_POINTS`]) are assigned sequentially; the
//! result is the same either way (each label depends on its point only).

use nalgebra::{Point3, Vector3};
use rand::RngExt;
use rayon::prelude::*;

use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};
use crate::random::rng_from_seed;

/// k-means parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KMeansSettings {
    /// Maximum Lloyd iterations (>= 1).
    pub max_iterations: usize,
    /// Stop when no centre moves farther than this (m, >= 0).
    pub tolerance: f64,
    /// Seed of the k-means++ initialisation.
    pub seed: u64,
}

impl Default for KMeansSettings {
    /// 300 iterations, 1e-9 m tolerance, seed 0.
    fn default() -> Self {
        Self { max_iterations: 300, tolerance: 1e-9, seed: 0 }
    }
}

/// Result of [`kmeans`].
#[derive(Debug, Clone, PartialEq)]
pub struct KMeans {
    /// Cluster centres (k of them).
    pub centres: Vec<Point3<f64>>,
    /// Cluster of each point (index into `centres`).
    pub labels: Vec<usize>,
    /// Sum of squared distances of points to their centres (m^2).
    pub inertia: f64,
    /// Lloyd iterations run.
    pub iterations: usize,
    /// Whether a stopping criterion other than `max_iterations` was met.
    pub converged: bool,
}

/// Clusters `cloud` into `k` groups; see the module documentation.
///
/// Fails on `k = 0`, `k` larger than the number of points, or invalid settings.
///
/// ```
/// use dexplan_geometry::PointCloud;
/// use dexplan_geometry::cluster::{kmeans, KMeansSettings};
/// use nalgebra::Point3;
/// let pts = vec![Point3::new(0.0, 0.0, 0.0), Point3::new(0.1, 0.0, 0.0), Point3::new(5.0, 0.0, 0.0), Point3::new(5.1, 0.0, 0.0)];
/// let km = kmeans(&PointCloud::new(pts).unwrap(), 2, &KMeansSettings::default()).unwrap();
/// assert_eq!(km.labels[0], km.labels[1]);
/// assert_ne!(km.labels[0], km.labels[2]);
/// ```
pub fn kmeans(cloud: &PointCloud, k: usize, settings: &KMeansSettings) -> Result<KMeans> {
    kmeans_points(cloud.points(), k, settings)
}

/// Inputs with at least this many points are assigned to centres in parallel (rayon).
pub const PARALLEL_MIN_POINTS: usize = 4096;

/// [`kmeans`] on a point slice. Fails like [`kmeans`], and on non-finite points.
///
/// ```
/// use dexplan_geometry::cluster::{kmeans_points, KMeansSettings};
/// use nalgebra::Point3;
/// let pts = [Point3::new(0.0, 0.0, 0.0), Point3::new(0.2, 0.0, 0.0), Point3::new(4.0, 0.0, 0.0)];
/// let km = kmeans_points(&pts, 2, &KMeansSettings::default()).unwrap();
/// assert_eq!(km.labels[0], km.labels[1]);
/// assert!((km.centres[km.labels[0]].x - 0.1).abs() < 1e-12);
/// ```
pub fn kmeans_points(points: &[Point3<f64>], k: usize, settings: &KMeansSettings) -> Result<KMeans> {
    let n = points.len();
    if let Some(i) = points.iter().position(|p| !p.coords.iter().all(|v| v.is_finite())) {
        return Err(GeometryError::invalid(format!("k-means: point {i} is not finite: {}", points[i])));
    }
    if k == 0 {
        return Err(GeometryError::invalid("k-means needs k >= 1 clusters, got 0"));
    }
    if k > n {
        return Err(GeometryError::invalid(format!(
            "k-means asked for k = {k} clusters but the cloud has only {n} points"
        )));
    }
    if settings.max_iterations == 0 {
        return Err(GeometryError::invalid("k-means max_iterations must be at least 1, got 0"));
    }
    if !(settings.tolerance.is_finite() && settings.tolerance >= 0.0) {
        return Err(GeometryError::invalid(format!(
            "k-means tolerance must be finite and >= 0, got {}",
            settings.tolerance
        )));
    }
    let mut centres = kmeans_plus_plus(points, k, settings.seed);
    let mut labels = vec![usize::MAX; n];
    let mut sums = vec![Vector3::zeros(); k];
    let mut counts = vec![0usize; k];
    let mut iterations = 0;
    let mut converged = false;
    while iterations < settings.max_iterations {
        iterations += 1;
        let relabel = |(label, p): (&mut usize, &Point3<f64>)| {
            let (best, _) = nearest_centre(&centres, p);
            let moved = usize::from(*label != best);
            *label = best;
            moved
        };
        let changed: usize = if n < PARALLEL_MIN_POINTS {
            labels.iter_mut().zip(points).map(relabel).sum()
        } else {
            labels.par_iter_mut().zip(points.par_iter()).map(relabel).sum()
        };
        if changed == 0 {
            converged = true;
            break;
        }
        sums.iter_mut().for_each(|s| *s = Vector3::zeros());
        counts.iter_mut().for_each(|c| *c = 0);
        for (p, &l) in points.iter().zip(&labels) {
            sums[l] += p.coords;
            counts[l] += 1;
        }
        let mut max_shift: f64 = 0.0;
        for ((c, s), &m) in centres.iter_mut().zip(&sums).zip(&counts) {
            if m > 0 {
                let new = Point3::from(s / m as f64);
                max_shift = max_shift.max((new - *c).norm());
                *c = new;
            }
        }
        if max_shift <= settings.tolerance {
            // Labels are consistent with the (unmoved) centres up to the tolerance.
            converged = true;
            break;
        }
    }
    // Final assignment so labels match the returned centres exactly.
    let final_label = |(l, p): (&mut usize, &Point3<f64>)| *l = nearest_centre(&centres, p).0;
    if n < PARALLEL_MIN_POINTS {
        labels.iter_mut().zip(points).for_each(final_label);
    } else {
        labels.par_iter_mut().zip(points.par_iter()).for_each(final_label);
    }
    let inertia = points.iter().zip(&labels).map(|(p, &l)| (p - centres[l]).norm_squared()).sum();
    Ok(KMeans { centres, labels, inertia, iterations, converged })
}

/// Index and squared distance of the nearest centre (ties to the lower index).
fn nearest_centre(centres: &[Point3<f64>], p: &Point3<f64>) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (j, c) in centres.iter().enumerate() {
        let d2 = (p - c).norm_squared();
        if d2 < best.1 {
            best = (j, d2);
        }
    }
    best
}

/// k-means++ seeding; `1 <= k <= points.len()`.
fn kmeans_plus_plus(points: &[Point3<f64>], k: usize, seed: u64) -> Vec<Point3<f64>> {
    let n = points.len();
    let mut rng = rng_from_seed(seed);
    let mut used = vec![false; n];
    let first = rng.random_range(0..n);
    used[first] = true;
    let mut centres = Vec::with_capacity(k);
    centres.push(points[first]);
    let mut d2: Vec<f64> = points.iter().map(|p| (p - points[first]).norm_squared()).collect();
    while centres.len() < k {
        let total: f64 = d2.iter().sum();
        let pick = if total > 0.0 && total.is_finite() {
            let r = rng.random::<f64>() * total;
            let mut acc = 0.0;
            let mut chosen = None;
            let mut last_positive = 0;
            for (i, &w) in d2.iter().enumerate() {
                if w > 0.0 {
                    last_positive = i;
                    acc += w;
                    if acc > r {
                        chosen = Some(i);
                        break;
                    }
                }
            }
            chosen.unwrap_or(last_positive)
        } else {
            (0..n).find(|&i| !used[i]).unwrap_or(0)
        };
        used[pick] = true;
        let c = points[pick];
        centres.push(c);
        for (w, p) in d2.iter_mut().zip(points) {
            *w = w.min((p - c).norm_squared());
        }
    }
    centres
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_and_coincident_points() {
        let c = PointCloud::new(vec![Point3::origin(); 3]).unwrap();
        let s = KMeansSettings::default();
        assert!(kmeans(&c, 0, &s).is_err());
        let err = kmeans(&c, 4, &s).unwrap_err();
        assert!(err.to_string().contains("only 3 points"), "{err}");
        assert!(kmeans(&c, 2, &KMeansSettings { max_iterations: 0, ..s }).is_err());
        assert!(kmeans(&c, 2, &KMeansSettings { tolerance: f64::NAN, ..s }).is_err());
        let km = kmeans(&c, 3, &s).unwrap();
        assert_eq!(km.centres.len(), 3);
        assert_eq!(km.inertia, 0.0);
        assert!(km.labels.iter().all(|&l| l < 3));
    }

    #[test]
    fn slice_and_cloud_agree_and_non_finite_is_an_error() {
        // Enough points for the parallel path, and a small prefix for the sequential one.
        let pts: Vec<_> = (0..PARALLEL_MIN_POINTS + 100)
            .map(|i| {
                let t = i as f64 * 0.618;
                Point3::new(t.sin() * (1.0 + (i % 3) as f64), t.cos(), (i % 7) as f64 * 0.1)
            })
            .collect();
        let s = KMeansSettings { seed: 5, ..Default::default() };
        for n in [50, pts.len()] {
            let cloud = PointCloud::new(pts[..n].to_vec()).unwrap();
            assert_eq!(kmeans(&cloud, 4, &s).unwrap(), kmeans_points(&pts[..n], 4, &s).unwrap());
        }
        let bad = [Point3::origin(), Point3::new(f64::NAN, 0.0, 0.0)];
        let err = kmeans_points(&bad, 1, &s).unwrap_err();
        assert!(err.to_string().contains("point 1"), "{err}");
    }

    #[test]
    fn k_equals_n_gives_zero_inertia() {
        let pts: Vec<_> = (0..6).map(|i| Point3::new(i as f64, (i * i) as f64, 0.0)).collect();
        let km = kmeans(&PointCloud::new(pts).unwrap(), 6, &KMeansSettings::default()).unwrap();
        assert!(km.inertia < 1e-24);
        let mut l = km.labels.clone();
        l.sort_unstable();
        assert_eq!(l, (0..6).collect::<Vec<_>>());
    }
}
