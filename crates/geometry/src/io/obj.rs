//! Wavefront OBJ meshes: `v x y z [w | r g b]` and `f` statements with `v`,
//! `v/vt`, `v//vn` or `v/vt/vn` corners (1-based, negative = relative to the
//! last vertex); polygons are fan-triangulated. All other statements (`vt`,
//! `vn`, `g`, `o`, `s`, `usemtl`, `mtllib`, `l`, `p`, ...) and `#` comments are
//! ignored.

use std::fmt::Write as _;

use nalgebra::Point3;

use super::RawGeometry;
use super::text::{self, Lines};
use crate::error::{GeometryError, Origin, Result};
use crate::mesh::Mesh;

/// Reads an OBJ file's vertices and (triangulated) faces.
pub(crate) fn read(bytes: &[u8], origin: &Origin) -> Result<RawGeometry> {
    let mut points: Vec<Point3<f64>> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut poly: Vec<u32> = Vec::new();
    let mut faces = 0usize;
    for (n, line) in Lines::new(bytes, 1) {
        let at = origin.at_line(n);
        let mut words = text::words(text::strip_comment(line, b'#'));
        let Some(keyword) = words.next() else { continue };
        if keyword.eq_ignore_ascii_case(b"v") {
            let mut p = [0.0; 3];
            let mut found = 0;
            for (axis, tok) in words.enumerate() {
                if axis < 3 {
                    p[axis] = text::parse_f64(tok, &at, "a vertex coordinate")?;
                }
                found += 1;
            }
            if !(3..=7).contains(&found) {
                return Err(GeometryError::parse(
                    &at,
                    format!("wrong token count: 'v' needs 3 coordinates (up to 7 values), found {found}"),
                ));
            }
            text::check_point(&at, points.len(), p)?;
            points.push(Point3::new(p[0], p[1], p[2]));
        } else if keyword.eq_ignore_ascii_case(b"f") {
            poly.clear();
            for tok in words {
                let vertex = tok.split(|&b| b == b'/').next().unwrap_or(tok);
                let i = text::parse_i64(vertex, &at, "a face vertex index")?;
                let count = points.len() as i64;
                let resolved = if i > 0 { i - 1 } else { count + i };
                if i == 0 || resolved < 0 || resolved >= count {
                    return Err(GeometryError::parse(
                        &at,
                        format!(
                            "face {faces} has vertex index {i} out of range ({count} vertices defined so far; \
                             OBJ indices start at 1, negative ones count back from the last vertex)"
                        ),
                    ));
                }
                poly.push(resolved as u32);
            }
            if poly.len() < 3 {
                return Err(GeometryError::parse(
                    &at,
                    format!(
                        "wrong token count: face {faces} has {} vertices; at least 3 are needed",
                        poly.len()
                    ),
                ));
            }
            for k in 1..poly.len() - 1 {
                triangles.push([poly[0], poly[k], poly[k + 1]]);
            }
            faces += 1;
        }
    }
    Ok(RawGeometry { points, normals: None, triangles: Some(triangles) })
}

/// Encodes a mesh as OBJ (`v` and 1-based `f` lines).
pub(crate) fn write(mesh: &Mesh) -> Vec<u8> {
    let mut s = String::from("# written by dexplan\n");
    for p in mesh.vertices() {
        let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
    }
    for t in mesh.triangles() {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s.into_bytes()
}
