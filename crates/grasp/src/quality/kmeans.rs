//! Small seeded k-means (k-means++ seeding, Lloyd iterations) on 3-D points.
//!
//! Used by the `Q_gsp` contact extraction (thesis ch. 6, "extracting the center
//! points and the average normals by K-means"); the data sets are tiny (the
//! contact candidates of one finger link), so this is a plain O(n k) loop.

use nalgebra::Point3;
use rand::{Rng, RngExt};

/// Clusters `points` into `k` groups (fewer if there are fewer distinct points)
/// and writes each point's cluster index to `assignment`. Returns the number of
/// clusters. Deterministic for a given generator state; empty input gives 0.
pub fn kmeans(
    points: &[Point3<f64>],
    k: usize,
    max_iterations: usize,
    rng: &mut impl Rng,
    centres: &mut Vec<Point3<f64>>,
    assignment: &mut Vec<usize>,
) -> usize {
    centres.clear();
    assignment.clear();
    assignment.resize(points.len(), 0);
    if points.is_empty() || k == 0 {
        return 0;
    }
    // k-means++ seeding.
    centres.push(points[rng.random_range(0..points.len())]);
    let mut d2: Vec<f64> = points.iter().map(|p| (p - centres[0]).norm_squared()).collect();
    while centres.len() < k {
        let total: f64 = d2.iter().sum();
        if total.is_nan() || total <= 0.0 {
            break; // all remaining points coincide with a centre
        }
        let mut target = rng.random::<f64>() * total;
        let mut pick = d2.len() - 1;
        for (i, &d) in d2.iter().enumerate() {
            if target < d {
                pick = i;
                break;
            }
            target -= d;
        }
        let c = points[pick];
        centres.push(c);
        for (di, p) in d2.iter_mut().zip(points) {
            *di = di.min((p - c).norm_squared());
        }
    }
    let kk = centres.len();
    let mut sums = vec![(nalgebra::Vector3::zeros(), 0usize); kk];
    for iter in 0..max_iterations.max(1) {
        let mut changed = false;
        for (a, p) in assignment.iter_mut().zip(points) {
            let best = (0..kk)
                .min_by(|&x, &y| (p - centres[x]).norm_squared().total_cmp(&(p - centres[y]).norm_squared()))
                .unwrap_or(0);
            changed |= *a != best;
            *a = best;
        }
        if iter > 0 && !changed {
            break;
        }
        sums.iter_mut().for_each(|s| *s = (nalgebra::Vector3::zeros(), 0));
        for (&a, p) in assignment.iter().zip(points) {
            sums[a].0 += p.coords;
            sums[a].1 += 1;
        }
        for (c, (s, n)) in centres.iter_mut().zip(&sums) {
            if *n > 0 {
                *c = Point3::from(s / *n as f64);
            }
        }
    }
    kk
}

#[cfg(test)]
mod tests {
    use super::*;
    use dexplan_geometry::random::rng_from_seed;

    #[test]
    fn separates_two_blobs() {
        let mut pts = Vec::new();
        for i in 0..10 {
            let d = i as f64 * 0.01;
            pts.push(Point3::new(d, 0.0, 0.0));
            pts.push(Point3::new(5.0 + d, 0.0, 0.0));
        }
        let (mut c, mut a) = (Vec::new(), Vec::new());
        let k = kmeans(&pts, 2, 20, &mut rng_from_seed(3), &mut c, &mut a);
        assert_eq!(k, 2);
        for i in 0..10 {
            assert_eq!(a[2 * i], a[0]);
            assert_eq!(a[2 * i + 1], a[1]);
        }
        assert_ne!(a[0], a[1]);
        let mut xs: Vec<f64> = c.iter().map(|p| p.x).collect();
        xs.sort_by(f64::total_cmp);
        assert!((xs[0] - 0.045).abs() < 1e-12 && (xs[1] - 5.045).abs() < 1e-12);
    }

    #[test]
    fn duplicates_reduce_k() {
        let pts = [Point3::new(1.0, 2.0, 3.0); 5];
        let (mut c, mut a) = (Vec::new(), Vec::new());
        assert_eq!(kmeans(&pts, 3, 10, &mut rng_from_seed(1), &mut c, &mut a), 1);
        assert_eq!(kmeans(&[], 3, 10, &mut rng_from_seed(1), &mut c, &mut a), 0);
    }
}
