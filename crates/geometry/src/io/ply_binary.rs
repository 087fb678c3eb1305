//! Binary PLY bodies (little- and big-endian).
//!
//! Before anything is decoded or reserved, the smallest size every element
//! can take (its count times its fixed-size part) is checked against the data
//! length, so a header claiming a billion vertices fails at once. Vertex
//! elements made only of scalar properties (what Open3D, MeshLab, Blender and
//! PCL write) take a fast path: fixed-stride records decoded directly at
//! precomputed offsets, monomorphised for `float` and `double` coordinates.

use nalgebra::{Point3, Vector3};

use super::RawGeometry;
use super::ply::{Element, Property, Scalar, VertexLayout, push_polygon, vertex_count};
use crate::error::{GeometryError, Origin, Result};

/// Decodes a binary PLY body.
pub(crate) fn read(body: &[u8], elements: &[Element], big: bool, origin: &Origin) -> Result<RawGeometry> {
    let mut need = 0usize;
    for e in elements {
        let min = e.count.checked_mul(e.min_record_bytes()).and_then(|b| b.checked_add(need));
        match min {
            Some(b) if b <= body.len() => need = b,
            _ => {
                return Err(GeometryError::parse(
                    origin,
                    format!(
                        "truncated PLY data: header declares {} '{}' records of at least {} bytes each, \
                         more than the {} bytes of data",
                        e.count,
                        e.name,
                        e.min_record_bytes(),
                        body.len()
                    ),
                ));
            }
        }
    }
    let mut raw = RawGeometry::default();
    let mut cursor = Cursor { data: body, pos: 0, big };
    let mut seen_vertex = false;
    let num_vertices = vertex_count(elements);
    for e in elements {
        let fixed = e.props.iter().all(|p| matches!(p, Property::Scalar { .. }));
        if !seen_vertex && e.name.eq_ignore_ascii_case("vertex") {
            seen_vertex = true;
            let layout = VertexLayout::of(e, origin)?;
            if fixed {
                let len = e.count * e.min_record_bytes();
                let records = &body[cursor.pos..cursor.pos + len];
                fixed_vertices(records, e, layout, big, &mut raw);
                cursor.pos += len;
            } else {
                general_vertices(&mut cursor, e, layout, &mut raw, origin)?;
            }
        } else if let Some(list) = e.face_list().filter(|_| e.name.eq_ignore_ascii_case("face")) {
            raw.triangles = Some(faces(&mut cursor, e, list, num_vertices, origin)?);
        } else if fixed {
            cursor.pos += e.count * e.min_record_bytes();
        } else {
            let mut scratch = Vec::new();
            for r in 0..e.count {
                record(&mut cursor, e, None, &mut scratch, &mut Vec::new(), r, origin)?;
            }
        }
    }
    Ok(raw)
}

struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
    big: bool,
}

impl Cursor<'_> {
    fn take(&mut self, ty: Scalar) -> Option<f64> {
        let end = self.pos.checked_add(ty.size())?;
        let b = self.data.get(self.pos..end)?;
        self.pos = end;
        Some(ty.read(b, self.big))
    }

    fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }
}

fn truncated(e: &Element, r: usize, origin: &Origin) -> GeometryError {
    GeometryError::parse(
        origin,
        format!("truncated PLY data: the data ends inside '{}' record {r} of {}", e.name, e.count),
    )
}

/// Reads one record: scalars into `values` (lists as NaN), the items of list
/// property `keep_list` into `items`.
fn record(
    cursor: &mut Cursor<'_>,
    e: &Element,
    keep_list: Option<usize>,
    values: &mut Vec<f64>,
    items: &mut Vec<f64>,
    r: usize,
    origin: &Origin,
) -> Result<()> {
    values.clear();
    items.clear();
    for (p, prop) in e.props.iter().enumerate() {
        match prop {
            Property::Scalar { ty, .. } => {
                values.push(cursor.take(*ty).ok_or_else(|| truncated(e, r, origin))?)
            }
            Property::List { count, item, name } => {
                values.push(f64::NAN);
                let n = cursor.take(*count).ok_or_else(|| truncated(e, r, origin))?;
                if n < 0.0 {
                    return Err(GeometryError::parse(
                        origin,
                        format!("negative list count {n} for '{name}' in '{}' record {r}", e.name),
                    ));
                }
                let n = n as usize;
                if n.saturating_mul(item.size()) > cursor.remaining() {
                    return Err(truncated(e, r, origin));
                }
                if Some(p) == keep_list {
                    for _ in 0..n {
                        items.push(cursor.take(*item).ok_or_else(|| truncated(e, r, origin))?);
                    }
                } else {
                    cursor.pos += n * item.size();
                }
            }
        }
    }
    Ok(())
}

fn general_vertices(
    cursor: &mut Cursor<'_>,
    e: &Element,
    layout: VertexLayout,
    raw: &mut RawGeometry,
    origin: &Origin,
) -> Result<()> {
    let cap = e.count.min(cursor.remaining() / e.min_record_bytes().max(1));
    let mut points = Vec::with_capacity(cap);
    let mut normals = layout.normal.map(|_| Vec::with_capacity(cap));
    let (mut values, mut items) = (Vec::new(), Vec::new());
    for r in 0..e.count {
        record(cursor, e, None, &mut values, &mut items, r, origin)?;
        let p = layout.xyz.map(|i| values[i]);
        points.push(Point3::new(p[0], p[1], p[2]));
        if let (Some(nl), Some(ns)) = (layout.normal, normals.as_mut()) {
            let n = nl.map(|i| values[i]);
            ns.push(Vector3::new(n[0], n[1], n[2]));
        }
    }
    raw.points = points;
    raw.normals = normals;
    Ok(())
}

fn faces(
    cursor: &mut Cursor<'_>,
    e: &Element,
    list: usize,
    num_vertices: usize,
    origin: &Origin,
) -> Result<Vec<[u32; 3]>> {
    let mut triangles = Vec::with_capacity(e.count.min(cursor.remaining() / e.min_record_bytes().max(1)));
    let (mut values, mut poly) = (Vec::new(), Vec::new());
    for r in 0..e.count {
        record(cursor, e, Some(list), &mut values, &mut poly, r, origin)?;
        push_polygon(&poly, r, num_vertices, &mut triangles, origin)?;
    }
    Ok(triangles)
}

/// A floating-point type decoded straight from record bytes.
trait Coord: Copy {
    fn get(b: &[u8], big: bool) -> f64;
}

impl Coord for f32 {
    #[inline(always)]
    fn get(b: &[u8], big: bool) -> f64 {
        let mut a = [0u8; 4];
        a.copy_from_slice(&b[..4]);
        (if big { f32::from_be_bytes(a) } else { f32::from_le_bytes(a) }) as f64
    }
}

impl Coord for f64 {
    #[inline(always)]
    fn get(b: &[u8], big: bool) -> f64 {
        let mut a = [0u8; 8];
        a.copy_from_slice(&b[..8]);
        if big { f64::from_be_bytes(a) } else { f64::from_le_bytes(a) }
    }
}

/// Decodes a triplet at `off` of type `T` from one record.
#[inline(always)]
fn triplet<T: Coord>(rec: &[u8], off: [usize; 3], big: bool) -> [f64; 3] {
    [T::get(&rec[off[0]..], big), T::get(&rec[off[1]..], big), T::get(&rec[off[2]..], big)]
}

/// Decodes a triplet of any scalar types from one record.
#[inline(always)]
fn triplet_any(rec: &[u8], off: [usize; 3], ty: [Scalar; 3], big: bool) -> [f64; 3] {
    [ty[0].read(&rec[off[0]..], big), ty[1].read(&rec[off[1]..], big), ty[2].read(&rec[off[2]..], big)]
}

/// One pass over fixed-stride records: positions and (optionally) normals,
/// monomorphised for `T` when every used property has that type.
fn decode_all<T: Coord>(
    records: &[u8],
    stride: usize,
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    big: bool,
    raw: &mut RawGeometry,
) {
    let n = records.len() / stride;
    let mut points = Vec::with_capacity(n);
    match normal {
        Some(no) => {
            let mut normals = Vec::with_capacity(n);
            for rec in records.chunks_exact(stride) {
                let [x, y, z] = triplet::<T>(rec, xyz, big);
                let [a, b, c] = triplet::<T>(rec, no, big);
                points.push(Point3::new(x, y, z));
                normals.push(Vector3::new(a, b, c));
            }
            raw.normals = Some(normals);
        }
        None => points.extend(records.chunks_exact(stride).map(|rec| {
            let [x, y, z] = triplet::<T>(rec, xyz, big);
            Point3::new(x, y, z)
        })),
    }
    raw.points = points;
}

/// Fixed-stride records whose used fields all have floating-point type `ty`
/// (also PCD's `DATA binary`); returns false, doing nothing, for other types.
pub(crate) fn decode_float_records(
    records: &[u8],
    stride: usize,
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    ty: Scalar,
    big: bool,
    raw: &mut RawGeometry,
) -> bool {
    match ty {
        _ if stride == 0 => return false,
        Scalar::F32 => decode_all::<f32>(records, stride, xyz, normal, big, raw),
        Scalar::F64 => decode_all::<f64>(records, stride, xyz, normal, big, raw),
        _ => return false,
    }
    true
}

/// The fast path: fixed-stride vertex records (only scalar properties).
fn fixed_vertices(records: &[u8], e: &Element, layout: VertexLayout, big: bool, raw: &mut RawGeometry) {
    let mut offsets = Vec::with_capacity(e.props.len());
    let mut types = Vec::with_capacity(e.props.len());
    let mut off = 0;
    for p in &e.props {
        if let Property::Scalar { ty, .. } = p {
            offsets.push(off);
            types.push(*ty);
            off += ty.size();
        }
    }
    let stride = off;
    if stride == 0 {
        return;
    }
    let xyz = layout.xyz.map(|i| offsets[i]);
    let normal = layout.normal.map(|nl| nl.map(|i| offsets[i]));
    let used: Vec<Scalar> =
        layout.xyz.iter().chain(layout.normal.iter().flatten()).map(|&i| types[i]).collect();
    if used.iter().all(|&t| t == Scalar::F32) {
        decode_all::<f32>(records, stride, xyz, normal, big, raw);
    } else if used.iter().all(|&t| t == Scalar::F64) {
        decode_all::<f64>(records, stride, xyz, normal, big, raw);
    } else {
        let ty = layout.xyz.map(|i| types[i]);
        raw.points = records
            .chunks_exact(stride)
            .map(|rec| {
                let [x, y, z] = triplet_any(rec, xyz, ty, big);
                Point3::new(x, y, z)
            })
            .collect();
        raw.normals = layout.normal.map(|nl| {
            let (no, nt) = (nl.map(|i| offsets[i]), nl.map(|i| types[i]));
            records
                .chunks_exact(stride)
                .map(|rec| {
                    let [a, b, c] = triplet_any(rec, no, nt, big);
                    Vector3::new(a, b, c)
                })
                .collect()
        });
    }
}
