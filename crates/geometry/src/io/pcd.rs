//! PCD v0.7 (Point Cloud Library) clouds: `DATA ascii`, `binary` and
//! `binary_compressed` (LZF, fields stored column by column).
//!
//! Header keywords (any case, as PCL writes them in upper case) are
//! `VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA`; `#`
//! lines are comments. `SIZE`, `TYPE` (`F` 4/8, `I`/`U` 1/2/4/8) and `COUNT`
//! are honoured for every field, so `rgb`, `intensity`, padding `_` fields and
//! multi-count descriptors are skipped correctly. `x y z` are required;
//! `normal_x normal_y normal_z` are read when all three are present. Points
//! with NaN coordinates (PCL's marker for invalid points in organised clouds)
//! are rejected with their index: filter them out before exporting.

use std::fmt::Write as _;

use nalgebra::{Point3, Vector3};

use super::ply::Scalar;
use super::text::{self, Lines};
use super::{PcdEncoding, Precision, RawGeometry, lzf, ply_binary};
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Origin, Result};

#[derive(Debug, Clone)]
struct Field {
    name: String,
    size: usize,
    kind: u8,
    count: usize,
}

impl Field {
    fn bytes(&self) -> usize {
        self.size * self.count
    }
}

/// Decodes one little-endian value of a field's type (the caller checks the length).
fn value(kind: u8, size: usize, b: &[u8]) -> f64 {
    let mut a = [0u8; 8];
    a[..size].copy_from_slice(&b[..size]);
    match (kind, size) {
        (b'F', 4) => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
        (b'F', _) => f64::from_le_bytes(a),
        (b'U', _) => u64::from_le_bytes(a) as f64,
        // Sign-extend the `size`-byte integer.
        (_, _) => {
            let shift = 64 - 8 * size as u32;
            ((i64::from_le_bytes(a) << shift) >> shift) as f64
        }
    }
}

struct Header {
    fields: Vec<Field>,
    points: usize,
    data: PcdEncoding,
    body_start: usize,
    body_line: usize,
}

fn numbers(words: &[&str], at: &Origin, key: &str) -> Result<Vec<usize>> {
    words
        .iter()
        .map(|w| {
            w.parse::<usize>()
                .map_err(|_| GeometryError::parse(at, format!("invalid number '{w}' in PCD {key} line")))
        })
        .collect()
}

fn parse_header(bytes: &[u8], origin: &Origin) -> Result<Header> {
    let mut lines = Lines::new(bytes, 1);
    let (mut names, mut sizes, mut types, mut counts) = (None, None, None, None);
    let (mut width, mut height, mut points) = (None, None, None);
    for (n, line) in lines.by_ref() {
        let at = origin.at_line(n);
        let line = std::str::from_utf8(line)
            .map_err(|_| GeometryError::parse(&at, "PCD header line is not text (missing DATA line?)"))?;
        let words: Vec<&str> = line.split_ascii_whitespace().collect();
        let Some((key, rest)) = words.split_first() else { continue };
        if key.starts_with('#') {
            continue;
        }
        let one = |v: Vec<usize>| -> Result<usize> {
            match v[..] {
                [x] => Ok(x),
                _ => Err(GeometryError::parse(&at, format!("PCD {key} line needs exactly one number"))),
            }
        };
        match key.to_ascii_uppercase().as_str() {
            "VERSION" | "VIEWPOINT" => {}
            "FIELDS" | "COLUMNS" => names = Some(rest.iter().map(|s| s.to_string()).collect::<Vec<_>>()),
            "SIZE" => sizes = Some(numbers(rest, &at, "SIZE")?),
            "COUNT" => counts = Some(numbers(rest, &at, "COUNT")?),
            "TYPE" => types = Some(rest.iter().map(|s| s.to_ascii_uppercase()).collect::<Vec<_>>()),
            "WIDTH" => width = Some(one(numbers(rest, &at, "WIDTH")?)?),
            "HEIGHT" => height = Some(one(numbers(rest, &at, "HEIGHT")?)?),
            "POINTS" => points = Some(one(numbers(rest, &at, "POINTS")?)?),
            "DATA" => {
                let kind = rest.first().copied().unwrap_or("");
                let data = match kind.to_ascii_lowercase().as_str() {
                    "ascii" => PcdEncoding::Ascii,
                    "binary" => PcdEncoding::Binary,
                    "binary_compressed" => PcdEncoding::BinaryCompressed,
                    _ => {
                        return Err(GeometryError::UnsupportedFormat {
                            file: origin.file.clone(),
                            message: format!(
                                "unknown PCD DATA encoding '{kind}' (expected ascii, binary or binary_compressed)"
                            ),
                        });
                    }
                };
                let missing = |k: &str| GeometryError::parse(&at, format!("PCD header has no {k} line"));
                let names = names.ok_or_else(|| missing("FIELDS"))?;
                let sizes = sizes.ok_or_else(|| missing("SIZE"))?;
                let types = types.ok_or_else(|| missing("TYPE"))?;
                let counts = counts.unwrap_or_else(|| vec![1; names.len()]);
                if sizes.len() != names.len() || types.len() != names.len() || counts.len() != names.len() {
                    return Err(GeometryError::parse(
                        &at,
                        format!(
                            "PCD header lists {} FIELDS but {} SIZE, {} TYPE and {} COUNT entries",
                            names.len(),
                            sizes.len(),
                            types.len(),
                            counts.len()
                        ),
                    ));
                }
                let mut fields = Vec::with_capacity(names.len());
                for (((name, size), ty), count) in names.into_iter().zip(sizes).zip(types).zip(counts) {
                    let kind = ty.as_bytes().first().copied().unwrap_or(b'?');
                    let ok = ty.len() == 1
                        && match kind {
                            b'F' => matches!(size, 4 | 8),
                            b'I' | b'U' => matches!(size, 1 | 2 | 4 | 8),
                            _ => false,
                        };
                    if !ok {
                        return Err(GeometryError::parse(
                            &at,
                            format!(
                                "unsupported PCD field type: TYPE {ty} with SIZE {size} for field '{name}'"
                            ),
                        ));
                    }
                    if count == 0 || count > 1 << 20 {
                        return Err(GeometryError::parse(
                            &at,
                            format!("invalid PCD COUNT {count} for '{name}'"),
                        ));
                    }
                    fields.push(Field { name, size, kind, count });
                }
                let width = width.ok_or_else(|| missing("WIDTH"))?;
                let height = height.unwrap_or(1);
                let declared = width.checked_mul(height).ok_or_else(|| {
                    GeometryError::parse(&at, format!("PCD WIDTH {width} x HEIGHT {height} overflows"))
                })?;
                let points = points.unwrap_or(declared);
                if points != declared {
                    return Err(GeometryError::parse(
                        &at,
                        format!("PCD POINTS {points} differs from WIDTH x HEIGHT = {declared}"),
                    ));
                }
                return Ok(Header { fields, points, data, body_start: lines.position(), body_line: n + 1 });
            }
            other => return Err(GeometryError::parse(&at, format!("unknown PCD header keyword '{other}'"))),
        }
    }
    Err(GeometryError::parse(origin, "truncated PCD header: no DATA line"))
}

/// Reads a PCD file.
pub(crate) fn read(bytes: &[u8], origin: &Origin) -> Result<RawGeometry> {
    let h = parse_header(bytes, origin)?;
    let find = |name: &str| h.fields.iter().position(|f| f.name.eq_ignore_ascii_case(name));
    let missing = |axis: &str| GeometryError::parse(origin, format!("PCD file has no '{axis}' field"));
    let xyz = [
        find("x").ok_or_else(|| missing("x"))?,
        find("y").ok_or_else(|| missing("y"))?,
        find("z").ok_or_else(|| missing("z"))?,
    ];
    let normal = match (find("normal_x"), find("normal_y"), find("normal_z")) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let body = &bytes[h.body_start..];
    let stride: usize = h.fields.iter().map(Field::bytes).sum();
    // Byte offset of each field in a record (binary) or in the column block (compressed, per point).
    let offsets: Vec<usize> =
        h.fields.iter().scan(0, |o, f| Some(std::mem::replace(o, *o + f.bytes()))).collect();
    let truncated = |have: usize| {
        GeometryError::parse(
            origin,
            format!(
                "truncated PCD data: header declares {} points of {stride} bytes but only {have} bytes follow",
                h.points
            ),
        )
    };
    let total = h.points.checked_mul(stride).ok_or_else(|| truncated(body.len()))?;
    let mut raw = RawGeometry::default();
    match h.data {
        PcdEncoding::Ascii => return read_ascii(body, &h, xyz, normal, origin),
        PcdEncoding::Binary => {
            let records = body.get(..total).ok_or_else(|| truncated(body.len()))?;
            // Fast path: every used field a float of one width (what PCL writes).
            let used: Vec<&Field> =
                xyz.iter().chain(normal.iter().flatten()).map(|&f| &h.fields[f]).collect();
            let ty = match used[0].size {
                4 => Scalar::F32,
                _ => Scalar::F64,
            };
            if used.iter().all(|f| f.kind == b'F' && f.size == used[0].size) {
                let off = |f: [usize; 3]| f.map(|i| offsets[i]);
                if ply_binary::decode_float_records(
                    records,
                    stride,
                    off(xyz),
                    normal.map(off),
                    ty,
                    false,
                    &mut raw,
                ) {
                    return Ok(raw);
                }
            }
            let get = |i: usize, f: usize| {
                let fd = &h.fields[f];
                value(fd.kind, fd.size, &records[i * stride + offsets[f]..])
            };
            decode(h.points, get, xyz, normal, &mut raw);
        }
        PcdEncoding::BinaryCompressed => {
            let sizes = body.get(..8).ok_or_else(|| truncated(body.len()))?;
            let packed = u32::from_le_bytes([sizes[0], sizes[1], sizes[2], sizes[3]]) as usize;
            let unpacked = u32::from_le_bytes([sizes[4], sizes[5], sizes[6], sizes[7]]) as usize;
            let data = body.get(8..8 + packed).ok_or_else(|| {
                GeometryError::parse(
                    origin,
                    format!(
                        "truncated PCD data: {packed} compressed bytes declared, {} follow",
                        body.len() - 8
                    ),
                )
            })?;
            if unpacked != total || unpacked > packed.saturating_mul(lzf::MAX_RATIO).saturating_add(64) {
                return Err(GeometryError::parse(
                    origin,
                    format!(
                        "PCD binary_compressed sizes are inconsistent: {unpacked} bytes uncompressed declared, \
                         {total} needed for {} points, from {packed} compressed bytes",
                        h.points
                    ),
                ));
            }
            let columns = lzf::decompress(data, unpacked).map_err(|m| {
                GeometryError::parse(origin, format!("corrupt PCD binary_compressed data: {m}"))
            })?;
            let get = |i: usize, f: usize| {
                let fd = &h.fields[f];
                value(fd.kind, fd.size, &columns[h.points * offsets[f] + i * fd.bytes()..])
            };
            decode(h.points, get, xyz, normal, &mut raw);
        }
    }
    Ok(raw)
}

fn decode(
    n: usize,
    get: impl Fn(usize, usize) -> f64,
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    raw: &mut RawGeometry,
) {
    raw.points = (0..n).map(|i| Point3::new(get(i, xyz[0]), get(i, xyz[1]), get(i, xyz[2]))).collect();
    raw.normals =
        normal.map(|nf| (0..n).map(|i| Vector3::new(get(i, nf[0]), get(i, nf[1]), get(i, nf[2]))).collect());
}

fn read_ascii(
    body: &[u8],
    h: &Header,
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    origin: &Origin,
) -> Result<RawGeometry> {
    let width: usize = h.fields.iter().map(|f| f.count).sum();
    // First token of each field on a line.
    let starts: Vec<usize> =
        h.fields.iter().scan(0, |o, f| Some(std::mem::replace(o, *o + f.count))).collect();
    let cap = text::bounded_capacity(h.points, body.len(), 2 * width);
    let mut points = Vec::with_capacity(cap);
    let mut normals = normal.map(|_| Vec::with_capacity(cap));
    let mut lines = Lines::new(body, h.body_line);
    let mut tokens: Vec<&[u8]> = Vec::new();
    for i in 0..h.points {
        let (n, line) = loop {
            match lines.next() {
                Some((_, l)) if text::is_blank(text::strip_comment(l, b'#')) => continue,
                Some(x) => break x,
                None => {
                    return Err(GeometryError::parse(
                        &origin.at_line(lines.line_number()),
                        format!(
                            "truncated PCD data: header declares {} points but the data ends after {i}",
                            h.points
                        ),
                    ));
                }
            }
        };
        let at = origin.at_line(n);
        tokens.clear();
        tokens.extend(text::words(line));
        if tokens.len() != width {
            return Err(GeometryError::parse(
                &at,
                format!("wrong token count for point {i}: expected {width} values, found {}", tokens.len()),
            ));
        }
        let get = |f: usize, what: &str| text::parse_f64(tokens[starts[f]], &at, what);
        let p = [get(xyz[0], "x")?, get(xyz[1], "y")?, get(xyz[2], "z")?];
        text::check_point(&at, i, p)?;
        points.push(Point3::new(p[0], p[1], p[2]));
        if let (Some(nf), Some(ns)) = (normal, normals.as_mut()) {
            let v = [get(nf[0], "normal_x")?, get(nf[1], "normal_y")?, get(nf[2], "normal_z")?];
            text::check_normal(&at, i, v)?;
            ns.push(Vector3::new(v[0], v[1], v[2]));
        }
    }
    if let Some((n, _)) = lines.find(|(_, l)| !text::is_blank(l)) {
        return Err(GeometryError::parse(
            &origin.at_line(n),
            format!("PCD data has more lines than the {} POINTS the header declares", h.points),
        ));
    }
    Ok(RawGeometry { points, normals, triangles: None })
}

/// Encodes a cloud as PCD v0.7.
pub(crate) fn write(cloud: &PointCloud, encoding: PcdEncoding, precision: Precision) -> Vec<u8> {
    let normals = cloud.normals();
    let k = if normals.is_some() { 6 } else { 3 };
    let (size, single) = if precision == Precision::Single { (4, true) } else { (8, false) };
    let names = if k == 6 { "x y z normal_x normal_y normal_z" } else { "x y z" };
    let rep = |s: &str| vec![s; k].join(" ");
    let data = match encoding {
        PcdEncoding::Ascii => "ascii",
        PcdEncoding::Binary => "binary",
        PcdEncoding::BinaryCompressed => "binary_compressed",
    };
    let n = cloud.len();
    let mut h =
        String::from("# .PCD v0.7 - Point Cloud Data file format (written by dexplan)\nVERSION 0.7\n");
    let _ = write!(
        h,
        "FIELDS {names}\nSIZE {}\nTYPE {}\nCOUNT {}\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n",
        rep(&size.to_string()),
        rep("F"),
        rep("1")
    );
    let row = |i: usize, c: usize| -> f64 {
        let p = cloud.points()[i];
        match (c, normals) {
            (0..3, _) => p[c],
            (_, Some(ns)) => ns[i][c - 3],
            _ => 0.0,
        }
    };
    let mut out = h.into_bytes();
    let put = |out: &mut Vec<u8>, v: f64| {
        if single {
            out.extend_from_slice(&(v as f32).to_le_bytes())
        } else {
            out.extend_from_slice(&v.to_le_bytes())
        }
    };
    match encoding {
        PcdEncoding::Ascii => {
            let mut line = String::new();
            for i in 0..n {
                line.clear();
                for c in 0..k {
                    let sep = if c == 0 { "" } else { " " };
                    let _ = if single {
                        write!(line, "{sep}{}", row(i, c) as f32)
                    } else {
                        write!(line, "{sep}{}", row(i, c))
                    };
                }
                line.push('\n');
                out.extend_from_slice(line.as_bytes());
            }
        }
        PcdEncoding::Binary => {
            for i in 0..n {
                for c in 0..k {
                    put(&mut out, row(i, c));
                }
            }
        }
        PcdEncoding::BinaryCompressed => {
            let mut columns = Vec::with_capacity(n * k * size);
            for c in 0..k {
                for i in 0..n {
                    put(&mut columns, row(i, c));
                }
            }
            let packed = lzf::compress(&columns);
            out.extend_from_slice(&(packed.len() as u32).to_le_bytes());
            out.extend_from_slice(&(columns.len() as u32).to_le_bytes());
            out.extend_from_slice(&packed);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_of_every_type_decode() {
        assert_eq!(value(b'I', 1, &[0xfe]), -2.0);
        assert_eq!(value(b'U', 1, &[0xfe]), 254.0);
        assert_eq!(value(b'I', 2, &(-300i16).to_le_bytes()), -300.0);
        assert_eq!(value(b'I', 8, &(-5i64).to_le_bytes()), -5.0);
        assert_eq!(value(b'F', 4, &1.5f32.to_le_bytes()), 1.5);
        assert_eq!(value(b'F', 8, &0.1f64.to_le_bytes()), 0.1);
    }
}
