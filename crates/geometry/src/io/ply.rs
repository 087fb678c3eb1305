//! Stanford PLY: header parsing, the ascii body and the writer (the binary
//! body is decoded in `ply_binary`).
//!
//! Accepted: `format ascii | binary_little_endian | binary_big_endian 1.0`;
//! `comment` / `obj_info` lines; any elements, of which `vertex` (`x y z`,
//! optional `nx ny nz` or `normal_x normal_y normal_z`) and `face` (a list
//! named `vertex_indices` or `vertex_index`, any integer count / index types)
//! are used and the rest skipped; scalar types `char uchar short ushort int
//! uint float double` and their `int8 ... float64` aliases. Keywords and names
//! are matched case-insensitively.

use std::fmt::Write as _;

use nalgebra::{Point3, Vector3};

use super::text::{self, Lines};
use super::{PlyEncoding, Precision, RawGeometry, ply_binary};
use crate::error::{GeometryError, Origin, Result};

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Self> {
        Some(match name.to_ascii_lowercase().as_str() {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    /// Size in bytes.
    pub(crate) fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Self::F32 | Self::F64)
    }

    /// Decodes one value from the first `size()` bytes of `b` (the caller checks the length).
    #[inline(always)]
    pub(crate) fn read(self, b: &[u8], big_endian: bool) -> f64 {
        macro_rules! get {
            ($t:ty, $n:literal) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                (if big_endian { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }) as f64
            }};
        }
        match self {
            Self::I8 => b[0] as i8 as f64,
            Self::U8 => b[0] as f64,
            Self::I16 => get!(i16, 2),
            Self::U16 => get!(u16, 2),
            Self::I32 => get!(i32, 4),
            Self::U32 => get!(u32, 4),
            Self::F32 => get!(f32, 4),
            Self::F64 => get!(f64, 8),
        }
    }
}

/// A property of an element.
#[derive(Debug, Clone)]
pub(crate) enum Property {
    /// One value.
    Scalar { name: String, ty: Scalar },
    /// A count followed by that many items.
    List { name: String, count: Scalar, item: Scalar },
}

impl Property {
    pub(crate) fn name(&self) -> &str {
        match self {
            Self::Scalar { name, .. } | Self::List { name, .. } => name,
        }
    }
}

/// An element declaration of the header.
#[derive(Debug, Clone)]
pub(crate) struct Element {
    pub(crate) name: String,
    pub(crate) count: usize,
    pub(crate) props: Vec<Property>,
}

impl Element {
    /// Smallest number of bytes one binary record can take (lists count as empty).
    pub(crate) fn min_record_bytes(&self) -> usize {
        self.props
            .iter()
            .map(|p| match p {
                Property::Scalar { ty, .. } => ty.size(),
                Property::List { count, .. } => count.size(),
            })
            .sum()
    }

    /// Index of the scalar property with one of `names`.
    pub(crate) fn scalar(&self, names: &[&str]) -> Option<usize> {
        self.props.iter().position(|p| {
            matches!(p, Property::Scalar { .. }) && names.iter().any(|n| p.name().eq_ignore_ascii_case(n))
        })
    }

    /// Index of the face list property (`vertex_indices` or `vertex_index`).
    pub(crate) fn face_list(&self) -> Option<usize> {
        self.props.iter().position(|p| {
            matches!(p, Property::List { .. })
                && (p.name().eq_ignore_ascii_case("vertex_indices")
                    || p.name().eq_ignore_ascii_case("vertex_index"))
        })
    }
}

/// Where the vertex fields are: property indices of x, y, z and the optional normal.
#[derive(Debug, Clone, Copy)]
pub(crate) struct VertexLayout {
    pub(crate) xyz: [usize; 3],
    pub(crate) normal: Option<[usize; 3]>,
}

impl VertexLayout {
    pub(crate) fn of(element: &Element, origin: &Origin) -> Result<Self> {
        let find = |names: &[&str]| element.scalar(names);
        let missing = |axis: &str| {
            GeometryError::parse(origin, format!("PLY element 'vertex' has no scalar property '{axis}'"))
        };
        let xyz = [
            find(&["x"]).ok_or_else(|| missing("x"))?,
            find(&["y"]).ok_or_else(|| missing("y"))?,
            find(&["z"]).ok_or_else(|| missing("z"))?,
        ];
        let normal = match (find(&["nx", "normal_x"]), find(&["ny", "normal_y"]), find(&["nz", "normal_z"])) {
            (Some(a), Some(b), Some(c)) => Some([a, b, c]),
            _ => None,
        };
        Ok(Self { xyz, normal })
    }
}

/// A parsed header: encoding, elements, and where the body starts.
pub(crate) struct Header {
    pub(crate) encoding: PlyEncoding,
    pub(crate) elements: Vec<Element>,
    pub(crate) body_start: usize,
    pub(crate) body_line: usize,
}

fn parse_header(bytes: &[u8], origin: &Origin) -> Result<Header> {
    let mut lines = Lines::new(bytes, 1);
    match lines.next() {
        Some((_, l)) if text::trim(l).eq_ignore_ascii_case(b"ply") => {}
        _ => {
            return Err(GeometryError::parse(&origin.at_line(1), "not a PLY file: first line must be 'ply'"));
        }
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for (n, line) in lines.by_ref() {
        let at = origin.at_line(n);
        let line = std::str::from_utf8(line)
            .map_err(|_| GeometryError::parse(&at, "PLY header line is not text (missing 'end_header'?)"))?;
        let words: Vec<&str> = line.split_ascii_whitespace().collect();
        let Some(keyword) = words.first() else { continue };
        match keyword.to_ascii_lowercase().as_str() {
            "comment" | "obj_info" => {}
            "format" => {
                let kind = words.get(1).copied().unwrap_or("");
                encoding = Some(match kind.to_ascii_lowercase().as_str() {
                    "ascii" => PlyEncoding::Ascii,
                    "binary_little_endian" => PlyEncoding::BinaryLittleEndian,
                    "binary_big_endian" => PlyEncoding::BinaryBigEndian,
                    _ => {
                        return Err(GeometryError::parse(
                            &at,
                            format!(
                                "unknown PLY format '{kind}' (expected ascii, binary_little_endian or \
                                 binary_big_endian)"
                            ),
                        ));
                    }
                });
            }
            "element" => {
                let (Some(name), Some(count), 3) = (words.get(1), words.get(2), words.len()) else {
                    return Err(GeometryError::parse(
                        &at,
                        "PLY 'element' line must be 'element <name> <count>'",
                    ));
                };
                let count = count.parse::<usize>().map_err(|_| {
                    GeometryError::parse(&at, format!("invalid PLY element count '{count}' for '{name}'"))
                })?;
                elements.push(Element { name: name.to_string(), count, props: Vec::new() });
            }
            "property" => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| GeometryError::parse(&at, "PLY 'property' line before any 'element'"))?;
                element.props.push(parse_property(&words, &at)?);
            }
            "end_header" => {
                let encoding =
                    encoding.ok_or_else(|| GeometryError::parse(&at, "PLY header has no 'format' line"))?;
                return Ok(Header { encoding, elements, body_start: lines.position(), body_line: n + 1 });
            }
            other => {
                return Err(GeometryError::parse(&at, format!("unknown PLY header keyword '{other}'")));
            }
        }
    }
    Err(GeometryError::parse(origin, "truncated PLY header: no 'end_header' line"))
}

fn parse_property(words: &[&str], at: &Origin) -> Result<Property> {
    let scalar = |name: &str| {
        Scalar::parse(name)
            .ok_or_else(|| GeometryError::parse(at, format!("unknown PLY property type '{name}'")))
    };
    match words {
        [_, list, count, item, name] if list.eq_ignore_ascii_case("list") => {
            let (count, item) = (scalar(count)?, scalar(item)?);
            if !count.is_integer() {
                return Err(GeometryError::parse(
                    at,
                    format!("PLY list '{name}' has a non-integer count type"),
                ));
            }
            Ok(Property::List { name: name.to_string(), count, item })
        }
        [_, ty, name] => Ok(Property::Scalar { name: name.to_string(), ty: scalar(ty)? }),
        _ => Err(GeometryError::parse(
            at,
            "PLY 'property' line must be 'property <type> <name>' or 'property list <type> <type> <name>'",
        )),
    }
}

/// Reads a PLY file: vertices (+ normals), and triangles if a `face` element exists.
pub(crate) fn read(bytes: &[u8], origin: &Origin) -> Result<RawGeometry> {
    let header = parse_header(bytes, origin)?;
    if !header.elements.iter().any(|e| e.name.eq_ignore_ascii_case("vertex")) {
        return Err(GeometryError::parse(origin, "PLY header declares no 'vertex' element"));
    }
    let body = &bytes[header.body_start..];
    match header.encoding {
        PlyEncoding::Ascii => read_ascii(body, header.body_line, &header.elements, origin),
        PlyEncoding::BinaryLittleEndian => ply_binary::read(body, &header.elements, false, origin),
        PlyEncoding::BinaryBigEndian => ply_binary::read(body, &header.elements, true, origin),
    }
}

/// Checks a face's indices and appends its fan triangulation.
pub(crate) fn push_polygon(
    poly: &[f64],
    face: usize,
    num_vertices: usize,
    triangles: &mut Vec<[u32; 3]>,
    origin: &Origin,
) -> Result<()> {
    if poly.len() < 3 {
        return Err(GeometryError::parse(
            origin,
            format!("face {face} has {} vertex indices; at least 3 are needed", poly.len()),
        ));
    }
    for &v in poly {
        if !(v >= 0.0 && v < num_vertices as f64 && v.fract() == 0.0) {
            return Err(GeometryError::parse(
                origin,
                format!(
                    "face {face} has vertex index {v} out of range (the file has {num_vertices} vertices)"
                ),
            ));
        }
    }
    for i in 1..poly.len() - 1 {
        triangles.push([poly[0] as u32, poly[i] as u32, poly[i + 1] as u32]);
    }
    Ok(())
}

fn read_ascii(body: &[u8], first_line: usize, elements: &[Element], origin: &Origin) -> Result<RawGeometry> {
    let mut lines = Lines::new(body, first_line);
    let mut raw = RawGeometry::default();
    let mut values: Vec<f64> = Vec::new();
    let mut poly: Vec<f64> = Vec::new();
    let mut num_vertices = None;
    for element in elements {
        let is_vertex = element.name.eq_ignore_ascii_case("vertex") && raw.points.is_empty();
        let face_list = if element.name.eq_ignore_ascii_case("face") { element.face_list() } else { None };
        let layout = if is_vertex { Some(VertexLayout::of(element, origin)?) } else { None };
        if let Some(layout) = layout {
            // Each value takes at least two bytes ("0 ").
            let cap = text::bounded_capacity(element.count, lines.remaining(), 2 * element.props.len());
            raw.points.reserve(cap);
            if layout.normal.is_some() {
                raw.normals = Some(Vec::with_capacity(cap));
            }
        }
        if face_list.is_some() {
            raw.triangles =
                Some(Vec::with_capacity(text::bounded_capacity(element.count, lines.remaining(), 8)));
        }
        for record in 0..element.count {
            let (n, line) = loop {
                match lines.next() {
                    Some((_, l)) if text::is_blank(l) => continue,
                    Some(x) => break x,
                    None => {
                        return Err(GeometryError::parse(
                            &origin.at_line(lines.line_number()),
                            format!(
                                "truncated PLY data: header declares {} '{}' records but the data ends after {record}",
                                element.count, element.name
                            ),
                        ));
                    }
                }
            };
            let at = origin.at_line(n);
            let mut tokens = text::words(line);
            values.clear();
            poly.clear();
            let mut found = 0;
            let wrong = |found: usize| {
                GeometryError::parse(
                    &at,
                    format!(
                        "wrong token count for '{}' record {record}: found only {found} values",
                        element.name
                    ),
                )
            };
            for (p, prop) in element.props.iter().enumerate() {
                let tok = tokens.next().ok_or_else(|| wrong(found))?;
                found += 1;
                let value = text::parse_f64(tok, &at, &format!("property '{}'", prop.name()))?;
                match prop {
                    Property::Scalar { .. } => values.push(value),
                    Property::List { .. } => {
                        values.push(f64::NAN);
                        if !(value >= 0.0 && value.fract() == 0.0 && value <= line.len() as f64) {
                            return Err(GeometryError::parse(
                                &at,
                                format!("invalid list count '{value}' for property '{}'", prop.name()),
                            ));
                        }
                        for _ in 0..value as usize {
                            let tok = tokens.next().ok_or_else(|| wrong(found))?;
                            found += 1;
                            let item = text::parse_f64(tok, &at, &format!("list '{}'", prop.name()))?;
                            if Some(p) == face_list {
                                poly.push(item);
                            }
                        }
                    }
                }
            }
            if tokens.next().is_some() {
                return Err(GeometryError::parse(
                    &at,
                    format!(
                        "wrong token count for '{}' record {record}: more values than its {} properties",
                        element.name,
                        element.props.len()
                    ),
                ));
            }
            if let Some(layout) = layout {
                let p = layout.xyz.map(|i| values[i]);
                text::check_point(&at, record, p)?;
                raw.points.push(Point3::new(p[0], p[1], p[2]));
                if let (Some(nl), Some(normals)) = (layout.normal, raw.normals.as_mut()) {
                    let v = nl.map(|i| values[i]);
                    normals.push(Vector3::new(v[0], v[1], v[2]));
                }
            }
            if let Some(triangles) = raw.triangles.as_mut().filter(|_| face_list.is_some()) {
                let nv = *num_vertices.get_or_insert(vertex_count(elements));
                push_polygon(&poly, record, nv, triangles, &at)?;
            }
        }
    }
    Ok(raw)
}

/// Number of vertices the header declares.
pub(crate) fn vertex_count(elements: &[Element]) -> usize {
    elements.iter().find(|e| e.name.eq_ignore_ascii_case("vertex")).map_or(0, |e| e.count)
}

/// Encodes vertices (+ normals) and optional triangles as PLY.
pub(crate) fn write(
    points: &[Point3<f64>],
    normals: Option<&[Vector3<f64>]>,
    triangles: Option<&[[u32; 3]]>,
    encoding: PlyEncoding,
    precision: Precision,
) -> Vec<u8> {
    let fmt = match encoding {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::BinaryBigEndian => "binary_big_endian",
    };
    let ty = if precision == Precision::Single { "float" } else { "double" };
    let mut h =
        format!("ply\nformat {fmt} 1.0\ncomment written by dexplan\nelement vertex {}\n", points.len());
    let mut names = vec!["x", "y", "z"];
    if normals.is_some() {
        names.extend(["nx", "ny", "nz"]);
    }
    for name in &names {
        let _ = writeln!(h, "property {ty} {name}");
    }
    if let Some(tris) = triangles {
        let _ = write!(h, "element face {}\nproperty list uchar uint vertex_indices\n", tris.len());
    }
    h.push_str("end_header\n");
    let mut out = h.into_bytes();
    let row = |i: usize| {
        let p = points[i];
        let n = normals.map(|ns| ns[i]);
        [p.x, p.y, p.z].into_iter().chain(n.into_iter().flat_map(|n| [n.x, n.y, n.z]))
    };
    let big = encoding == PlyEncoding::BinaryBigEndian;
    let mut line = String::new();
    for i in 0..points.len() {
        if encoding == PlyEncoding::Ascii {
            line.clear();
            for (k, v) in row(i).enumerate() {
                let sep = if k == 0 { "" } else { " " };
                match precision {
                    Precision::Single => write!(line, "{sep}{}", v as f32),
                    Precision::Double => write!(line, "{sep}{v}"),
                }
                .ok();
            }
            line.push('\n');
            out.extend_from_slice(line.as_bytes());
        } else {
            for v in row(i) {
                match (precision, big) {
                    (Precision::Single, false) => out.extend_from_slice(&(v as f32).to_le_bytes()),
                    (Precision::Single, true) => out.extend_from_slice(&(v as f32).to_be_bytes()),
                    (Precision::Double, false) => out.extend_from_slice(&v.to_le_bytes()),
                    (Precision::Double, true) => out.extend_from_slice(&v.to_be_bytes()),
                }
            }
        }
    }
    for t in triangles.unwrap_or(&[]) {
        if encoding == PlyEncoding::Ascii {
            out.extend_from_slice(format!("3 {} {} {}\n", t[0], t[1], t[2]).as_bytes());
        } else {
            out.push(3);
            for v in t {
                out.extend_from_slice(&if big { v.to_be_bytes() } else { v.to_le_bytes() });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalars_decode_in_both_byte_orders() {
        assert_eq!(Scalar::I8.read(&[0xff], false), -1.0);
        assert_eq!(Scalar::U16.read(&[1, 2], false), 513.0);
        assert_eq!(Scalar::U16.read(&[1, 2], true), 258.0);
        assert_eq!(Scalar::I32.read(&(-7i32).to_be_bytes(), true), -7.0);
        assert_eq!(Scalar::F64.read(&0.1f64.to_le_bytes(), false), 0.1);
        assert_eq!(Scalar::parse("FLOAT32"), Some(Scalar::F32));
        assert_eq!(Scalar::parse("half"), None);
    }

    #[test]
    fn fan_triangulation_and_index_checks() {
        let o = Origin::file("f");
        let mut tris = Vec::new();
        push_polygon(&[0.0, 1.0, 2.0, 3.0, 4.0], 0, 5, &mut tris, &o).unwrap();
        assert_eq!(tris, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
        assert!(push_polygon(&[0.0, 1.0, 5.0], 1, 5, &mut tris, &o).is_err());
        assert!(push_polygon(&[0.0, 1.0, 1.5], 1, 5, &mut tris, &o).is_err());
    }
}
