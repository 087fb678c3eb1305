//! XYZ and CSV text clouds: one point per line, `x y z` or `x y z nx ny nz`,
//! separated by whitespace or commas; `#` starts a comment; blank lines are
//! skipped. Every data line must have as many values as the first one.
//!
//! CSV files may begin with a header line (its first field is not a number):
//! its column names select `x`, `y`, `z` and optionally `nx ny nz` (or
//! `normal_x normal_y normal_z`) in any order, any other columns being
//! skipped. Without a header the columns are positional.

use std::fmt::Write as _;

use nalgebra::{Point3, Vector3};

use super::RawGeometry;
use super::text::{self, Lines};
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Origin, Result};

/// Column positions of the coordinates (and normals) in a line.
struct Columns {
    width: usize,
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
}

fn header_columns(names: &[&[u8]], at: &Origin) -> Result<Columns> {
    let find = |alias: &[&str]| {
        names.iter().position(|n| alias.iter().any(|a| text::trim(n).eq_ignore_ascii_case(a.as_bytes())))
    };
    let axis = |alias: &[&str]| {
        find(alias).ok_or_else(|| {
            GeometryError::parse(
                at,
                format!("CSV header has no column named '{}' (columns x, y, z required)", alias[0]),
            )
        })
    };
    let xyz = [axis(&["x"])?, axis(&["y"])?, axis(&["z"])?];
    let normal = match (find(&["nx", "normal_x"]), find(&["ny", "normal_y"]), find(&["nz", "normal_z"])) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    Ok(Columns { width: names.len(), xyz, normal })
}

/// Reads an XYZ (`csv == false`) or CSV text cloud.
pub(crate) fn read(bytes: &[u8], origin: &Origin, csv: bool) -> Result<RawGeometry> {
    let mut columns: Option<Columns> = None;
    let mut points = Vec::with_capacity(text::bounded_capacity(bytes.len(), bytes.len(), 24));
    let mut normals: Vec<Vector3<f64>> = Vec::new();
    for (n, line) in Lines::new(bytes, 1) {
        let line = text::strip_comment(line, b'#');
        if text::is_blank(line) {
            continue;
        }
        let at = origin.at_line(n);
        let tokens = text::fields(line);
        let cols = match &columns {
            Some(c) => c,
            None => {
                let first_is_number = text::parse_f64(tokens[0], &at, "x").is_ok();
                let c = if csv && !first_is_number {
                    columns = Some(header_columns(&tokens, &at)?);
                    continue;
                } else {
                    match tokens.len() {
                        3 => Columns { width: 3, xyz: [0, 1, 2], normal: None },
                        6 => Columns { width: 6, xyz: [0, 1, 2], normal: Some([3, 4, 5]) },
                        k => {
                            return Err(GeometryError::parse(
                                &at,
                                format!(
                                    "wrong token count: expected 3 (x y z) or 6 (x y z nx ny nz) values, found {k}"
                                ),
                            ));
                        }
                    }
                };
                columns.insert(c)
            }
        };
        if tokens.len() != cols.width {
            return Err(GeometryError::parse(
                &at,
                format!(
                    "wrong token count: expected {} values as on the first line, found {}",
                    cols.width,
                    tokens.len()
                ),
            ));
        }
        let value = |i: usize, what: &str| text::parse_f64(tokens[i], &at, what);
        let index = points.len();
        let p = [value(cols.xyz[0], "x")?, value(cols.xyz[1], "y")?, value(cols.xyz[2], "z")?];
        text::check_point(&at, index, p)?;
        points.push(Point3::new(p[0], p[1], p[2]));
        if let Some(nc) = cols.normal {
            let v = [value(nc[0], "nx")?, value(nc[1], "ny")?, value(nc[2], "nz")?];
            text::check_normal(&at, index, v)?;
            normals.push(Vector3::new(v[0], v[1], v[2]));
        }
    }
    let has_normals = columns.is_some_and(|c| c.normal.is_some());
    Ok(RawGeometry { points, normals: has_normals.then_some(normals), triangles: None })
}

/// Encodes a cloud as XYZ (space-separated) or CSV (with an `x,y,z[,nx,ny,nz]` header).
pub(crate) fn write(cloud: &PointCloud, csv: bool) -> Vec<u8> {
    let sep = if csv { "," } else { " " };
    let mut s = String::new();
    if csv {
        s.push_str(if cloud.has_normals() { "x,y,z,nx,ny,nz\n" } else { "x,y,z\n" });
    }
    for (i, p) in cloud.points().iter().enumerate() {
        let _ = write!(s, "{}{sep}{}{sep}{}", p.x, p.y, p.z);
        if let Some(n) = cloud.normals().map(|ns| ns[i]) {
            let _ = write!(s, "{sep}{}{sep}{}{sep}{}", n.x, n.y, n.z);
        }
        s.push('\n');
    }
    s.into_bytes()
}
