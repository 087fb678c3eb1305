//! Hyperplanes through six points in R^6 for the dedicated wrench-space hull
//! ([`super::hull6`]; thesis ch. 4 Fig. 4.9(d), ch. 6 eq. 6.13): a Householder QR
//! of the five edge vectors gives the unit normal (last column of `Q`, backward
//! stable) and `|det R|` (`5!` times the 5-volume of the facet simplex).

/// Dimension of the wrench space.
pub(crate) const D: usize = 6;

#[inline]
pub(crate) fn dot(a: &[f64; D], b: &[f64; D]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// Unit normal, offset and `|det R|` of the hyperplane through six points,
/// oriented so that `interior` is on the negative side. `None` if the points are
/// (numerically) affinely dependent or the interior point is on the plane.
pub(crate) fn plane(points: &[[f64; D]], v: &[u32; D], interior: &[f64; D]) -> Option<([f64; D], f64, f64)> {
    let p0 = &points[v[0] as usize];
    let mut a = [[0.0; D]; 5];
    for (c, col) in a.iter_mut().enumerate() {
        let q = &points[v[c + 1] as usize];
        for r in 0..D {
            col[r] = q[r] - p0[r];
        }
    }
    // Householder QR of the 6x5 matrix with columns a[c]; reflectors kept in a[c][c..].
    let mut betas = [0.0; 5];
    let mut area = 1.0;
    for j in 0..5 {
        let norm2: f64 = a[j][j..].iter().map(|x| x * x).sum();
        let norm = norm2.sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        let alpha = if a[j][j] > 0.0 { -norm } else { norm };
        area *= norm;
        a[j][j] -= alpha;
        let u2 = norm2 - 2.0 * alpha * (a[j][j] + alpha) + alpha * alpha;
        // u = x - alpha e1, |u|^2 = |x|^2 - 2 alpha x_0 + alpha^2 (x_0 before the update).
        let beta = if u2 > 0.0 { 2.0 / u2 } else { 0.0 };
        betas[j] = beta;
        let (head, tail) = a.split_at_mut(j + 1);
        let u = &head[j];
        for col in tail.iter_mut() {
            let s: f64 = (j..D).map(|r| u[r] * col[r]).sum::<f64>() * beta;
            for r in j..D {
                col[r] -= s * u[r];
            }
        }
    }
    // Normal = Q e_6 = H_0 H_1 ... H_4 e_6.
    let mut n = [0.0; D];
    n[D - 1] = 1.0;
    for j in (0..5).rev() {
        let u = &a[j];
        let s: f64 = (j..D).map(|r| u[r] * n[r]).sum::<f64>() * betas[j];
        for r in j..D {
            n[r] -= s * u[r];
        }
    }
    let len = dot(&n, &n).sqrt();
    if !(len > 0.5 && len.is_finite()) {
        return None;
    }
    n.iter_mut().for_each(|x| *x /= len);
    let mut offset = -v.iter().map(|&i| dot(&n, &points[i as usize])).sum::<f64>() / D as f64;
    let dc = dot(&n, interior) + offset;
    if !(dc.is_finite() && dc != 0.0 && area.is_finite() && area > 0.0) {
        return None;
    }
    if dc > 0.0 {
        n.iter_mut().for_each(|x| *x = -*x);
        offset = -offset;
    }
    Some((n, offset, area))
}
