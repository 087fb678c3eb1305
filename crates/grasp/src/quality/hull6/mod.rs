//! A dedicated convex hull in six dimensions (the grasp wrench space, thesis ch. 4
//! Fig. 4.9(d) and ch. 6 eq. 6.13), the only hull code of the project.
//!
//! Algorithm: Quickhull (Barber, Dobkin & Huhdanpaa 1996) specialised to `d = 6`
//! and simplicial facets. An initial 6-simplex is chosen greedily (each vertex
//! the point farthest from the affine hull of the previous ones); every other
//! point goes to the outside set of the first facet it lies above. Repeatedly the
//! farthest point of a non-empty outside set is added: the facets it sees are
//! found by a breadth-first search over facet neighbours, the horizon ridges
//! (5-vertex faces between a visible and a non-visible facet) are coned to the
//! new point, the new facets are linked across their shared ridges, and the
//! orphaned outside points are redistributed over the new facets only (exact:
//! a point above a visible facet that is below every new facet lies in
//! `conv(p, visible facets)`, hence inside the new hull).
//!
//! Planes during the build: a new facet contains a horizon ridge shared by the
//! visible facet `f` and the kept facet `g`, so its plane is the combination
//! `pi = -d_g(p) pi_f + d_f(p) pi_g` that vanishes at the new point `p` (about 20
//! flops instead of a factorisation). These planes steer only the combinatorial
//! decisions; at the end every surviving facet's plane is recomputed from its six
//! vertices by a Householder QR of the five edge vectors (unit normal = last
//! column of `Q`, backward stable; `|det R| = 5!` times the facet's 5-volume),
//! oriented away from the centroid of the initial simplex, which stays interior.
//! The volume is `sum_f area_f h_f / 6` with `h_f` the centroid's distance to
//! facet `f`, so no separate triangulation pass is needed.
//!
//! Robustness: a point counts as above a facet only if its distance exceeds
//! `eps = 32 u S` (`u` the unit round-off, `S` the largest coordinate sum); points
//! within `eps` of the hull are treated as inside (the hull then differs from the
//! exact one by at most `eps` in every facet offset). Every new facet must leave
//! the interior point strictly inside and be locally convex with each neighbour
//! (the neighbour's opposite vertex below it within `1e3 eps`), and every new
//! ridge must be shared by exactly two new facets. Finally a certificate checks
//! every input point against every exact facet plane (at most `1e-12 S` above):
//! every facet plane supports the hull, and the complex is checked to tile its
//! boundary exactly once (ridge pairing, no folds, covering degree one; see
//! `check`). If any check fails, the build is repeated on joggled input (see
//! `joggle`, as Qhull's `QJ`); [`Hull6Status::Failed`] only if every joggle fails
//! too (never seen on grasp wrench sets).
//!
//! Depth-only builds (epsilon, force closure: only the facet nearest the origin
//! matters) run in expanding-polytope order (the EPA of collision detection): the
//! inner polytope `I` (hull of the points added so far) grows only by the point
//! farthest above one of its candidate facets, those whose build-time offset is
//! within `1e-8 S` of the largest; points above other facets are never added.
//! When no point is above a candidate, the candidates' exact planes are computed
//! and certified against every input point. Then the largest candidate offset is
//! exact for the full hull `P`: `I` is inside `P`, so `P`'s depth is at least
//! `I`'s, and a certified candidate plane supports `P`, so `P`'s depth is at most
//! its distance (with the origin outside, it separates: only the sign of the
//! offset is then meaningful). The build-time planes of the non-candidates are
//! accurate to about `1e-14 S`; if a candidate's build-time plane is off by more
//! than a quarter of the margin, the build counts as failed (and is joggled). For 4 contacts x 8
//! edges this adds few points and is about 20x faster than the full build. All buffers live in [`Hull6`] and are
//! reused, so repeated builds do not allocate once they have grown.

mod check;
mod depth;
mod epa;
mod joggle;
mod vertices;

use super::facet_plane::{D, dot, plane};
/// Missing index.
const NONE: u32 = u32::MAX;
/// Facet-count cap (a safety net against runaway input; far above any grasp).
const MAX_FACETS: usize = 2_000_000;
/// Largest distance of an input point above a final facet, relative to the
/// coordinate scale `S`, that the certificate accepts.
const CERTIFICATE_TOL: f64 = 1e-12;

#[derive(Debug, Clone, Copy)]
struct Facet {
    /// Vertex indices; `nb[k]` is the neighbour across the ridge without `v[k]`.
    v: [u32; D],
    nb: [u32; D],
    normal: [f64; D],
    offset: f64,
    /// `|det R|` of the edge QR: `5!` times the facet's 5-volume.
    area: f64,
    /// Head of the outside-point list (linked through `Hull6::next`).
    outside: u32,
    furthest: u32,
    furthest_dist: f64,
    alive: bool,
    /// Epoch of the last visibility test and its outcome.
    mark: u32,
    visible: bool,
    /// Distance of the point being added (valid when `mark` is the current epoch).
    dist: f64,
}

impl Facet {
    /// A live facet with no outside points and no visibility mark yet.
    fn new(v: [u32; D], nb: [u32; D], normal: [f64; D], offset: f64, area: f64) -> Self {
        Self {
            v,
            nb,
            normal,
            offset,
            area,
            outside: NONE,
            furthest: NONE,
            furthest_dist: 0.0,
            alive: true,
            mark: 0,
            visible: false,
            dist: 0.0,
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Horizon {
    /// The ridge, ascending vertex indices.
    ridge: [u32; 5],
    /// The non-visible facet across it and the visible facet it replaces.
    g: u32,
    f: u32,
}

#[derive(Debug, Clone, Copy)]
struct Slot {
    key: [u32; 4],
    facet: u32,
    j: u8,
    stamp: u32,
}

/// Outcome of [`Hull6::build`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hull6Status {
    /// A full-dimensional hull was built; query it with the accessors.
    Full,
    /// The points do not span six dimensions (or fewer than seven were given).
    Flat,
    /// A precision check failed on the exact and on every joggled input.
    Failed,
}

/// Reusable workspace and result of the specialised 6-D hull (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct Hull6 {
    facets: Vec<Facet>,
    free: Vec<u32>,
    next: Vec<u32>,
    /// Facet whose outside set holds each point (`NONE`: a vertex or inside).
    owner: Vec<u32>,
    pending: Vec<u32>,
    stack: Vec<u32>,
    visible: Vec<u32>,
    horizon: Vec<Horizon>,
    new_facets: Vec<u32>,
    ridges: Vec<([u32; 4], u32, u8)>,
    table: Vec<Slot>,
    stamp: u32,
    orphans: Vec<u32>,
    is_vertex: Vec<bool>,
    rank: Vec<u8>,
    basis: Vec<[[f64; D]; D]>,
    epoch: u32,
    interior: [f64; D],
    eps: f64,
    /// Joggled copy of the input (see `joggle`) and the joggle size of the last build.
    jog: Vec<[f64; D]>,
    joggle: f64,
}

#[inline]
fn distance(f: &Facet, q: &[f64; D]) -> f64 {
    dot(&f.normal, q) + f.offset
}

impl Hull6 {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    /// Builds the hull of `points` (see the module docs) with exact planes and
    /// areas of every facet and the hull vertices. Non-finite input is reported
    /// as [`Hull6Status::Flat`].
    pub fn build(&mut self, points: &[[f64; D]]) -> Hull6Status {
        self.build_robust(points, true)
    }

    /// Like [`Hull6::build`], but only for [`Hull6::max_offset`] (epsilon and
    /// force closure): exact planes and the certificate only for the facets
    /// near the largest offset (see the module docs); [`Hull6::volume`],
    /// [`Hull6::facets`] and [`Hull6::is_vertex`] are then not meaningful, and a
    /// positive [`Hull6::max_offset`] (origin outside) only certifies its sign.
    pub fn build_depth_only(&mut self, points: &[[f64; D]]) -> Hull6Status {
        self.build_robust(points, false)
    }

    /// Largest coordinate change of the joggled retry that produced the last hull
    /// (0 when the exact build succeeded; see the module docs).
    pub fn joggle(&self) -> f64 {
        self.joggle
    }

    /// One build without joggling: `Failed` when a precision check fails.
    fn build_exact(&mut self, points: &[[f64; D]], full: bool) -> Hull6Status {
        self.facets.clear();
        self.free.clear();
        self.pending.clear();
        self.is_vertex.clear();
        let n = points.len();
        if n <= D || n >= NONE as usize || !points.iter().flatten().all(|x| x.is_finite()) {
            return Hull6Status::Flat;
        }
        let scale = points.iter().map(|p| p.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
        if scale == 0.0 {
            return Hull6Status::Flat;
        }
        self.eps = 32.0 * f64::EPSILON * scale;
        let Some(simplex) = self.initial_simplex(points, scale) else { return Hull6Status::Flat };
        if !self.init_facets(points, &simplex) {
            return Hull6Status::Failed;
        }
        self.next.clear();
        self.next.resize(n, NONE);
        self.owner.clear();
        self.owner.resize(n, NONE);
        self.is_vertex.resize(n, false);
        for &s in &simplex {
            self.is_vertex[s as usize] = true;
        }
        for q in 0..n as u32 {
            if self.is_vertex[q as usize] {
                continue;
            }
            let mut best = (NONE, self.eps);
            for fi in 0..self.facets.len() as u32 {
                let d = distance(&self.facets[fi as usize], &points[q as usize]);
                if d > best.1 {
                    best = (fi, d);
                }
            }
            if best.0 != NONE {
                self.push_outside(best.0, q, best.1);
            }
        }
        if full {
            self.pending.extend(0..self.facets.len() as u32);
            while let Some(fi) = self.pending.pop() {
                let f = &self.facets[fi as usize];
                if !f.alive || f.outside == NONE {
                    continue;
                }
                let p = f.furthest;
                if !self.add_point(points, p, fi) {
                    return Hull6Status::Failed;
                }
            }
        } else if !self.expand_near_origin(points, scale) {
            return Hull6Status::Failed;
        }
        if !full {
            return if self.finish_depth(points, scale) { Hull6Status::Full } else { Hull6Status::Failed };
        }
        // Exact planes (and areas) of the final facets, then the certificate:
        // every input point below every facet (see the module docs).
        for fi in 0..self.facets.len() {
            if !self.facets[fi].alive {
                continue;
            }
            let Some((normal, offset, area)) = plane(points, &self.facets[fi].v, &self.interior) else {
                return Hull6Status::Failed;
            };
            let f = &mut self.facets[fi];
            f.normal = normal;
            f.offset = offset;
            f.area = area;
        }
        let violation = self.max_violation(points);
        if violation.is_nan() || violation > CERTIFICATE_TOL * scale {
            return Hull6Status::Failed;
        }
        // Full builds: the facet complex itself is checked too (see `check`).
        if !self.complex_is_consistent(points, scale) {
            return Hull6Status::Failed;
        }
        self.mark_extreme_vertices();
        Hull6Status::Full
    }

    fn push_outside(&mut self, fi: u32, q: u32, d: f64) {
        self.owner[q as usize] = fi;
        let f = &mut self.facets[fi as usize];
        self.next[q as usize] = f.outside;
        f.outside = q;
        if f.furthest == NONE || d > f.furthest_dist {
            f.furthest = q;
            f.furthest_dist = d;
        }
    }

    /// Greedy initial simplex: seven points, each farthest from the affine hull
    /// of the previous ones. `None` if some residual is below `1e-10 scale`.
    fn initial_simplex(&self, points: &[[f64; D]], scale: f64) -> Option<[u32; D + 1]> {
        let mut simplex = [0u32; D + 1];
        let first = (0..points.len()).min_by(|&a, &b| points[a][0].total_cmp(&points[b][0]))?;
        simplex[0] = first as u32;
        let o = points[first];
        let mut basis = [[0.0; D]; D];
        for k in 0..D {
            let mut best = (0usize, -1.0f64, [0.0; D]);
            for (i, p) in points.iter().enumerate() {
                let mut r = [0.0; D];
                for c in 0..D {
                    r[c] = p[c] - o[c];
                }
                for b in &basis[..k] {
                    let s = dot(b, &r);
                    for c in 0..D {
                        r[c] -= s * b[c];
                    }
                }
                let len2 = dot(&r, &r);
                if len2 > best.1 {
                    best = (i, len2, r);
                }
            }
            let len = best.1.sqrt();
            if len.is_nan() || len <= 1e-10 * scale {
                return None;
            }
            // Re-orthogonalise once for accuracy.
            let mut r = best.2;
            for b in &basis[..k] {
                let s = dot(b, &r);
                for c in 0..D {
                    r[c] -= s * b[c];
                }
            }
            let len = dot(&r, &r).sqrt();
            for c in 0..D {
                basis[k][c] = r[c] / len;
            }
            simplex[k + 1] = best.0 as u32;
        }
        Some(simplex)
    }

    fn init_facets(&mut self, points: &[[f64; D]], simplex: &[u32; D + 1]) -> bool {
        let mut c = [0.0; D];
        for &s in simplex {
            for (cc, x) in c.iter_mut().zip(&points[s as usize]) {
                *cc += x / (D + 1) as f64;
            }
        }
        self.interior = c;
        // Facet i omits simplex vertex i; its neighbour across the ridge without
        // simplex vertex j is facet j.
        for i in 0..=D {
            let mut v = [0u32; D];
            let mut nb = [0u32; D];
            let mut k = 0;
            for (j, &sj) in simplex.iter().enumerate() {
                if j != i {
                    v[k] = sj;
                    nb[k] = j as u32;
                    k += 1;
                }
            }
            let Some((normal, offset, area)) = plane(points, &v, &self.interior) else { return false };
            self.facets.push(Facet::new(v, nb, normal, offset, area));
        }
        self.epoch = 0;
        true
    }

    /// Adds point `p` (in the outside set of facet `f0`). False on a failed check.
    fn add_point(&mut self, points: &[[f64; D]], p: u32, f0: u32) -> bool {
        let eps = self.eps;
        let pp = &points[p as usize];
        self.epoch = self.epoch.wrapping_add(1);
        let e = self.epoch;
        self.stack.clear();
        self.visible.clear();
        self.horizon.clear();
        {
            let f = &mut self.facets[f0 as usize];
            f.mark = e;
            f.visible = true;
            f.dist = distance(f, pp);
        }
        self.stack.push(f0);
        while let Some(fi) = self.stack.pop() {
            self.visible.push(fi);
            let f = self.facets[fi as usize];
            for k in 0..D {
                let gi = f.nb[k];
                let g = &mut self.facets[gi as usize];
                if g.mark != e {
                    g.mark = e;
                    g.dist = distance(g, pp);
                    g.visible = g.dist > eps;
                    if g.visible {
                        self.stack.push(gi);
                    }
                }
                if !g.visible {
                    let mut ridge = [0u32; 5];
                    let mut m = 0;
                    for (kk, &vv) in f.v.iter().enumerate() {
                        if kk != k {
                            ridge[m] = vv;
                            m += 1;
                        }
                    }
                    ridge.sort_unstable();
                    self.horizon.push(Horizon { ridge, g: gi, f: fi });
                }
            }
        }
        // The facet holding p must be visible (it always is in exact arithmetic).
        let owner = self.owner[p as usize];
        if owner != NONE && !(self.facets[owner as usize].mark == e && self.facets[owner as usize].visible) {
            return false;
        }
        self.owner[p as usize] = NONE;
        // Orphaned outside points.
        self.orphans.clear();
        for &fi in &self.visible {
            let mut q = self.facets[fi as usize].outside;
            while q != NONE {
                if q != p {
                    self.orphans.push(q);
                    self.owner[q as usize] = NONE;
                }
                q = self.next[q as usize];
            }
        }
        // Cone the horizon to p. Dead slots are recycled only after this step so
        // that neighbour replacement by old index stays unambiguous.
        self.new_facets.clear();
        self.ridges.clear();
        let tol = 1e3 * eps;
        for h in 0..self.horizon.len() {
            let Horizon { ridge, g, f } = self.horizon[h];
            let v = [p, ridge[0], ridge[1], ridge[2], ridge[3], ridge[4]];
            // The new plane contains the ridge, so it is a combination of the two
            // planes through it: pi = -d_g pi_f + d_f pi_g vanishes at p (see the
            // module docs; the final planes are recomputed exactly).
            let (ff, gg) = (&self.facets[f as usize], &self.facets[g as usize]);
            let (df, dg) = (ff.dist, gg.dist);
            let mut normal: [f64; D] = std::array::from_fn(|r| -dg * ff.normal[r] + df * gg.normal[r]);
            let len = dot(&normal, &normal).sqrt();
            let offset = (-dg * ff.offset + df * gg.offset) / len;
            normal.iter_mut().for_each(|x| *x /= len);
            if !(len > 0.0 && len.is_finite() && dot(&normal, &self.interior) + offset < -eps) {
                return false;
            }
            // The area is only known once the exact plane is recomputed at the end.
            let facet = Facet::new(v, [g, NONE, NONE, NONE, NONE, NONE], normal, offset, 0.0);
            let nf = match self.free.pop() {
                Some(slot) => {
                    self.facets[slot as usize] = facet;
                    slot
                }
                None => {
                    if self.facets.len() >= MAX_FACETS {
                        return false;
                    }
                    self.facets.push(facet);
                    (self.facets.len() - 1) as u32
                }
            };
            let gf = &mut self.facets[g as usize];
            let Some(m) = gf.nb.iter().position(|&x| x == f) else { return false };
            gf.nb[m] = nf;
            let apex = gf.v[m];
            if distance(&self.facets[nf as usize], &points[apex as usize]) > tol {
                return false;
            }
            self.new_facets.push(nf);
            for j in 0..5 {
                let mut key = [0u32; 4];
                let mut m = 0;
                for (jj, &r) in ridge.iter().enumerate() {
                    if jj != j {
                        key[m] = r;
                        m += 1;
                    }
                }
                self.ridges.push((key, nf, (j + 1) as u8));
            }
        }
        // Link the new facets across the ridges through p (open-addressing table;
        // every key must occur exactly twice).
        let size = (4 * self.ridges.len()).next_power_of_two().max(16);
        self.stamp = self.stamp.wrapping_add(1);
        if self.table.len() < size || self.stamp == 0 {
            self.table.clear();
            self.table.resize(size.max(self.table.len()), Slot { key: [0; 4], facet: NONE, j: 0, stamp: 0 });
            self.stamp = 1;
        }
        let mask = size - 1;
        for ri in 0..self.ridges.len() {
            let (key, a, ja) = self.ridges[ri];
            let mut hsh = 0xcbf2_9ce4_8422_2325u64;
            for &k in &key {
                hsh = (hsh ^ k as u64).wrapping_mul(0x0000_0100_0000_01b3);
            }
            let mut i = (hsh ^ (hsh >> 29)) as usize & mask;
            loop {
                let slot = &mut self.table[i];
                if slot.stamp != self.stamp {
                    *slot = Slot { key, facet: a, j: ja, stamp: self.stamp };
                    break;
                }
                if slot.key == key {
                    let (b, jb) = (slot.facet, slot.j);
                    if b == NONE || b == a {
                        return false;
                    }
                    slot.facet = NONE;
                    self.facets[a as usize].nb[ja as usize] = b;
                    self.facets[b as usize].nb[jb as usize] = a;
                    let apex_b = self.facets[b as usize].v[jb as usize];
                    let apex_a = self.facets[a as usize].v[ja as usize];
                    if distance(&self.facets[a as usize], &points[apex_b as usize]) > tol
                        || distance(&self.facets[b as usize], &points[apex_a as usize]) > tol
                    {
                        return false;
                    }
                    break;
                }
                i = (i + 1) & mask;
            }
        }
        for ri in 0..self.ridges.len() {
            let (_, a, ja) = self.ridges[ri];
            if self.facets[a as usize].nb[ja as usize] == NONE {
                return false;
            }
        }
        for &fi in &self.visible {
            self.facets[fi as usize].alive = false;
            self.free.push(fi);
        }
        // Redistribute the orphans over the new facets only (see the module docs).
        for oi in 0..self.orphans.len() {
            let q = self.orphans[oi];
            let mut best = (NONE, eps);
            for ni in 0..self.new_facets.len() {
                let nf = self.new_facets[ni];
                let d = distance(&self.facets[nf as usize], &points[q as usize]);
                if d > best.1 {
                    best = (nf, d);
                }
            }
            if best.0 != NONE {
                self.push_outside(best.0, q, best.1);
            }
        }
        for &nf in &self.new_facets {
            if self.facets[nf as usize].outside != NONE {
                self.pending.push(nf);
            }
        }
        true
    }

    fn alive(&self) -> impl Iterator<Item = &Facet> {
        self.facets.iter().filter(|f| f.alive)
    }

    /// Number of (simplicial) facets of the last full build.
    pub fn num_facets(&self) -> usize {
        self.alive().count()
    }

    /// Facets of the last full build: `(outward unit normal, offset, vertices)`
    /// with `normal . x + offset = 0` on the facet and `< 0` inside.
    pub fn facets(&self) -> impl Iterator<Item = (&[f64; D], f64, &[u32; D])> {
        self.alive().map(|f| (&f.normal, f.offset, &f.v))
    }

    /// Whether input point `i` is a hull vertex (last full build).
    pub fn is_vertex(&self, i: usize) -> bool {
        self.is_vertex.get(i).copied().unwrap_or(false)
    }

    /// Largest facet offset: minus the origin's distance to the boundary when it
    /// is inside (negative), positive when outside. `-inf` before a full build.
    pub fn max_offset(&self) -> f64 {
        self.alive().map(|f| f.offset).fold(f64::NEG_INFINITY, f64::max)
    }

    /// 6-D volume, `sum_f (area_f / 5!) h_f / 6` over the facets.
    pub fn volume(&self) -> f64 {
        let c = &self.interior;
        self.alive().map(|f| f.area * -(dot(&f.normal, c) + f.offset)).sum::<f64>() / 720.0
    }

    /// Largest signed distance of any point above any facet (0 or tiny for a
    /// correct hull); a verification aid for tests, O(facets x points).
    pub fn max_violation(&self, points: &[[f64; D]]) -> f64 {
        // A plain comparison keeps the inner loop branch-free (NaN cannot occur:
        // the points and final planes are finite).
        let mut worst = f64::NEG_INFINITY;
        for f in self.alive() {
            for p in points {
                let d = distance(f, p);
                worst = if d > worst { d } else { worst };
            }
        }
        worst
    }
}
