//! Hull-vertex classification of the 6-D hull (thesis ch. 6 eq. 6.13: `Q_cond`
//! uses the vertex matrix `W` of the grasp wrench space).

use super::{D, Hull6, dot};

/// Smallest residual of a facet normal, orthogonalised against the normals seen
/// before at the same vertex, that counts as a new direction.
const VERTEX_RANK_TOL: f64 = 1e-9;

impl Hull6 {
    /// A facet vertex is a hull vertex only if the normals of its incident facets
    /// span all six dimensions; otherwise it lies in the relative interior of a
    /// flat face (several coplanar simplicial facets) and is not extreme.
    pub(super) fn mark_extreme_vertices(&mut self) {
        let n = self.is_vertex.len();
        self.rank.clear();
        self.rank.resize(n, 0);
        self.basis.resize(n, [[0.0; D]; D]);
        for f in self.facets.iter().filter(|f| f.alive) {
            for &v in &f.v {
                let (k, b) = (&mut self.rank[v as usize], &mut self.basis[v as usize]);
                if *k as usize == D {
                    continue;
                }
                let mut r = f.normal;
                for _ in 0..2 {
                    for bi in &b[..*k as usize] {
                        let s = dot(bi, &r);
                        r.iter_mut().zip(bi).for_each(|(x, y)| *x -= s * y);
                    }
                }
                let len = dot(&r, &r).sqrt();
                if len > VERTEX_RANK_TOL {
                    b[*k as usize] = r.map(|x| x / len);
                    *k += 1;
                }
            }
        }
        for (flag, &k) in self.is_vertex.iter_mut().zip(&self.rank) {
            *flag = k as usize == D;
        }
    }
}
