//! STL meshes, ascii and binary.
//!
//! Detection: a file is binary when its size is exactly `84 + 50 n` bytes with
//! `n` the little-endian count at byte 80, whatever its header says (many
//! exporters start binary headers with `solid`); otherwise it must be ascii
//! text starting with `solid`. Ascii keywords are case-insensitive (`SOLID`,
//! `FACET NORMAL`, ...); facets with more than three vertices are
//! fan-triangulated. STL repeats shared vertices in every facet: identical
//! positions are merged on reading, so the mesh is indexed (first occurrence order).

use std::collections::HashMap;
use std::fmt::Write as _;

use nalgebra::Point3;

use super::text::{self, Lines};
use super::{RawGeometry, StlEncoding};
use crate::error::{GeometryError, Origin, Result};
use crate::mesh::Mesh;

const HEADER: usize = 80;
const RECORD: usize = 50;

/// Reads an STL file (format detected as described in the module docs).
pub(crate) fn read(bytes: &[u8], origin: &Origin) -> Result<RawGeometry> {
    if bytes.len() >= HEADER + 4 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        let expected = (HEADER + 4) as u64 + RECORD as u64 * n;
        if expected == bytes.len() as u64 {
            return read_binary(&bytes[HEADER + 4..], n as usize, origin);
        }
        if !starts_with_solid(bytes) {
            return Err(GeometryError::parse(
                origin,
                format!(
                    "truncated or corrupt binary STL: header declares {n} triangles ({expected} bytes) but the \
                     file has {} bytes (and it is not ascii STL: no leading 'solid')",
                    bytes.len()
                ),
            ));
        }
    } else if !starts_with_solid(bytes) {
        return Err(GeometryError::parse(
            origin,
            format!(
                "truncated STL: not ascii (no leading 'solid') and a binary STL needs at least 84 bytes, \
                 the file has {}",
                bytes.len()
            ),
        ));
    }
    read_ascii(bytes, origin).map_err(|e| match e {
        GeometryError::Parse { origin, message } if bytes.len() >= HEADER + 4 => GeometryError::Parse {
            origin,
            message: format!(
                "{message} (the file starts with 'solid' but is not valid ascii STL; read as binary, its size \
                 does not match the triangle count at byte 80)"
            ),
        },
        other => other,
    })
}

fn starts_with_solid(bytes: &[u8]) -> bool {
    let t = text::trim(&bytes[..bytes.len().min(64)]);
    t.len() >= 5 && t[..5].eq_ignore_ascii_case(b"solid")
}

/// Merges identical positions into an indexed vertex list.
#[derive(Default)]
struct Welder {
    points: Vec<Point3<f64>>,
    index: HashMap<[u64; 3], u32>,
}

impl Welder {
    fn add(&mut self, p: [f64; 3]) -> u32 {
        // +0.0 turns -0.0 into 0.0 so both weld together.
        let key = p.map(|v| (v + 0.0).to_bits());
        let next = self.points.len() as u32;
        *self.index.entry(key).or_insert_with(|| {
            self.points.push(Point3::new(p[0], p[1], p[2]));
            next
        })
    }
}

fn non_finite(origin: &Origin, facet: usize, p: [f64; 3]) -> GeometryError {
    GeometryError::parse(
        origin,
        format!(
            "facet {facet} has a non-finite (NaN or infinite) vertex coordinate ({}, {}, {})",
            p[0], p[1], p[2]
        ),
    )
}

fn read_binary(records: &[u8], n: usize, origin: &Origin) -> Result<RawGeometry> {
    let mut welder = Welder::default();
    let mut triangles = Vec::with_capacity(n);
    for (t, rec) in records.chunks_exact(RECORD).enumerate() {
        let mut tri = [0u32; 3];
        for (k, corner) in tri.iter_mut().enumerate() {
            let at = 12 + 12 * k;
            let p = [0, 4, 8].map(|o| {
                let b = &rec[at + o..at + o + 4];
                f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64
            });
            if !p.iter().all(|v| v.is_finite()) {
                return Err(non_finite(origin, t, p));
            }
            *corner = welder.add(p);
        }
        triangles.push(tri);
    }
    Ok(RawGeometry { points: welder.points, normals: None, triangles: Some(triangles) })
}

/// Tokens of an ascii STL with their line numbers.
struct Tokens<'a, I: Iterator<Item = (usize, &'a [u8])>> {
    iter: std::iter::Peekable<I>,
    line: usize,
    origin: &'a Origin,
}

impl<'a, I: Iterator<Item = (usize, &'a [u8])>> Tokens<'a, I> {
    fn next(&mut self, what: &str) -> Result<(usize, &'a [u8])> {
        let (n, w) = self.iter.next().ok_or_else(|| {
            GeometryError::parse(
                &self.origin.at_line(self.line),
                format!("truncated ascii STL: the file ends where {what} was expected"),
            )
        })?;
        self.line = n;
        Ok((n, w))
    }

    fn expect(&mut self, keyword: &str) -> Result<usize> {
        let (n, w) = self.next(&format!("'{keyword}'"))?;
        keyword_is(self.origin, (n, w), keyword)?;
        Ok(n)
    }

    fn number(&mut self, what: &str) -> Result<f64> {
        let (n, w) = self.next(what)?;
        text::parse_f64(w, &self.origin.at_line(n), what)
    }

    /// Skips the remaining tokens of line `n` (a solid's name).
    fn skip_line(&mut self, n: usize) {
        while self.iter.next_if(|&(m, _)| m == n).is_some() {}
    }
}

fn keyword_is(origin: &Origin, (n, w): (usize, &[u8]), keyword: &str) -> Result<()> {
    if w.eq_ignore_ascii_case(keyword.as_bytes()) {
        Ok(())
    } else {
        Err(GeometryError::parse(
            &origin.at_line(n),
            format!("expected '{keyword}' in ascii STL, found '{}'", text::show(w)),
        ))
    }
}

fn read_ascii(bytes: &[u8], origin: &Origin) -> Result<RawGeometry> {
    let iter = Lines::new(bytes, 1).flat_map(|(n, line)| text::words(line).map(move |w| (n, w)));
    let mut tokens = Tokens { iter: iter.peekable(), line: 1, origin };
    let mut welder = Welder::default();
    let mut triangles = Vec::new();
    let mut poly: Vec<u32> = Vec::new();
    let mut facet = 0usize;
    // One or more solids, each `solid [name] facet* endsolid [name]`.
    while tokens.iter.peek().is_some() {
        let n = tokens.expect("solid")?;
        tokens.skip_line(n);
        loop {
            let tok = tokens.next("'facet' or 'endsolid'")?;
            if tok.1.eq_ignore_ascii_case(b"endsolid") {
                tokens.skip_line(tok.0);
                break;
            }
            keyword_is(origin, tok, "facet")?;
            tokens.expect("normal")?;
            for _ in 0..3 {
                tokens.number("a facet normal component")?;
            }
            tokens.expect("outer")?;
            tokens.expect("loop")?;
            poly.clear();
            loop {
                let tok = tokens.next("'vertex' or 'endloop'")?;
                if tok.1.eq_ignore_ascii_case(b"endloop") {
                    break;
                }
                keyword_is(origin, tok, "vertex")?;
                let mut p = [0.0; 3];
                for v in &mut p {
                    *v = tokens.number("a vertex coordinate")?;
                }
                if !p.iter().all(|v| v.is_finite()) {
                    return Err(non_finite(&origin.at_line(tok.0), facet, p));
                }
                poly.push(welder.add(p));
            }
            let end = tokens.expect("endfacet")?;
            if poly.len() < 3 {
                return Err(GeometryError::parse(
                    &origin.at_line(end),
                    format!("facet {facet} has {} vertices; at least 3 are needed", poly.len()),
                ));
            }
            for k in 1..poly.len() - 1 {
                triangles.push([poly[0], poly[k], poly[k + 1]]);
            }
            facet += 1;
        }
    }
    Ok(RawGeometry { points: welder.points, normals: None, triangles: Some(triangles) })
}

/// Encodes a mesh as STL; facet normals are the triangles' unit normals (zero when degenerate).
pub(crate) fn write(mesh: &Mesh, encoding: StlEncoding) -> Vec<u8> {
    let normal = |t: usize| mesh.face_normal(t).map_or([0.0; 3], |n| [n.x, n.y, n.z]);
    match encoding {
        StlEncoding::Binary => {
            let mut out = Vec::with_capacity(HEADER + 4 + RECORD * mesh.num_triangles());
            let mut header = [b' '; HEADER];
            let title = b"binary STL written by dexplan";
            header[..title.len()].copy_from_slice(title);
            out.extend_from_slice(&header);
            out.extend_from_slice(&(mesh.num_triangles() as u32).to_le_bytes());
            for t in 0..mesh.num_triangles() {
                let corners = mesh.triangle(t).map(|p| [p.x, p.y, p.z]);
                for v in std::iter::once(normal(t)).chain(corners).flatten() {
                    out.extend_from_slice(&(v as f32).to_le_bytes());
                }
                out.extend_from_slice(&[0, 0]);
            }
            out
        }
        StlEncoding::Ascii => {
            let mut s = String::from("solid dexplan\n");
            for t in 0..mesh.num_triangles() {
                let n = normal(t);
                let _ = writeln!(s, "  facet normal {} {} {}\n    outer loop", n[0], n[1], n[2]);
                for p in mesh.triangle(t) {
                    let _ = writeln!(s, "      vertex {} {} {}", p.x, p.y, p.z);
                }
                s.push_str("    endloop\n  endfacet\n");
            }
            s.push_str("endsolid dexplan\n");
            s.into_bytes()
        }
    }
}
