//! Point-cloud and mesh file formats: PLY, PCD, XYZ/CSV, OBJ and STL.
//!
//! All readers are hand-written, take the whole file as bytes and never panic
//! or allocate more than the data can hold: counts declared in headers are
//! checked against the remaining byte length before anything is reserved.
//! Every malformed input gives [`GeometryError::Parse`] (with the 1-based line
//! for text formats) or [`GeometryError::UnsupportedFormat`], naming the
//! problem: truncated data, wrong token counts, non-numeric tokens, NaN or
//! infinite coordinates (with the point index), zero-length normals, face
//! indices out of range, unknown format variants.
//!
//! | format | read | write | notes |
//! |---|---|---|---|
//! | PLY | ascii, binary LE/BE | all three | any numeric property type; faces (any list types) make a mesh |
//! | PCD | ascii, binary, binary_compressed (LZF) | all three | `x y z [normal_x normal_y normal_z]`, other fields skipped |
//! | XYZ / CSV | text | text | `x y z [nx ny nz]`; CSV may start with a header line naming columns |
//! | OBJ | `v`, `f` (v, v/vt, v//vn, v/vt/vn, negative) | `v`, `f` | other statements ignored |
//! | STL | ascii and binary (detected by size) | both | identical vertices are merged on reading |
//!
//! Reading a mesh file as a cloud ([`read_cloud`] on `.obj` / `.stl`, or a PLY
//! with faces) gives the mesh's vertices (for PLY also its vertex normals).
//! Polygons with more than three vertices are fan-triangulated.
//!
//! Writers create or **overwrite** the given path; asking before replacing a
//! file is the caller's (the CLI's) job. Writers are lossless for `f64` data
//! unless [`Precision::Single`] is chosen (STL is always single precision
//! in binary form, as the format demands).

mod lzf;
mod obj;
mod pcd;
mod ply;
mod ply_binary;
mod stl;
mod text;
mod xyz;

use std::path::Path;

use nalgebra::{Point3, Vector3};

use crate::cloud::PointCloud;
use crate::error::{GeometryError, Origin, Result};
use crate::mesh::Mesh;

/// Point-cloud file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CloudFormat {
    /// Stanford PLY (`.ply`).
    Ply,
    /// Point Cloud Library PCD v0.7 (`.pcd`).
    Pcd,
    /// Whitespace- or comma-separated `x y z [nx ny nz]` lines (`.xyz`, `.txt`).
    Xyz,
    /// Comma-separated values with an optional header line (`.csv`).
    Csv,
}

/// Triangle-mesh file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MeshFormat {
    /// Stanford PLY with a `face` element (`.ply`).
    Ply,
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// STL, ascii or binary (`.stl`).
    Stl,
}

/// PLY data encodings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum PlyEncoding {
    /// `format ascii 1.0`.
    Ascii,
    /// `format binary_little_endian 1.0` (the default: compact and fast).
    #[default]
    BinaryLittleEndian,
    /// `format binary_big_endian 1.0`.
    BinaryBigEndian,
}

/// PCD `DATA` encodings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum PcdEncoding {
    /// `DATA ascii`.
    Ascii,
    /// `DATA binary` (the default).
    #[default]
    Binary,
    /// `DATA binary_compressed` (LZF-compressed, fields stored column by column).
    BinaryCompressed,
}

/// STL encodings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum StlEncoding {
    /// `solid ... endsolid` text.
    Ascii,
    /// 80-byte header, triangle count and 50-byte records (the default).
    #[default]
    Binary,
}

/// Floating-point width of written coordinates and normals (PLY and binary PCD).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Precision {
    /// 32-bit floats: half the size, the type PCL's `PointXYZ` expects; rounds to about 1e-7 relative.
    Single,
    /// 64-bit floats: lossless (the default).
    #[default]
    Double,
}

/// Encoding choices of the writers; formats ignore the fields that do not apply to them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct WriteOptions {
    /// Encoding of PLY files.
    pub ply: PlyEncoding,
    /// Encoding of PCD files.
    pub pcd: PcdEncoding,
    /// Encoding of STL files.
    pub stl: StlEncoding,
    /// Width of floating-point values in PLY and PCD files.
    pub precision: Precision,
}

/// What a reader found: positions, optional per-vertex normals, optional triangles.
#[derive(Debug, Default)]
pub(crate) struct RawGeometry {
    pub(crate) points: Vec<Point3<f64>>,
    pub(crate) normals: Option<Vec<Vector3<f64>>>,
    pub(crate) triangles: Option<Vec<[u32; 3]>>,
}

fn extension(path: &Path) -> Option<String> {
    path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase())
}

impl CloudFormat {
    /// The format named by a path's extension (`ply`, `pcd`, `xyz`, `txt`, `csv`; any case).
    ///
    /// ```
    /// use dexplan_geometry::io::CloudFormat;
    /// use std::path::Path;
    /// assert_eq!(CloudFormat::from_path(Path::new("scan.PCD")).unwrap(), CloudFormat::Pcd);
    /// assert!(CloudFormat::from_path(Path::new("scan.doc")).is_err());
    /// ```
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = extension(path).unwrap_or_default();
        Self::parse_name(&ext).ok_or_else(|| GeometryError::UnsupportedFormat {
            file: path.display().to_string(),
            message: format!(
                "unknown point-cloud extension '{ext}' (expected .ply, .pcd, .xyz, .txt or .csv; \
                 mesh files .obj and .stl are read as their vertices)"
            ),
        })
    }

    /// The format with a given name, e.g. from a `--format` option (`ply`, `pcd`, `xyz`, `csv`; any case).
    pub fn from_name(name: &str) -> Result<Self> {
        Self::parse_name(&name.to_ascii_lowercase()).ok_or_else(|| GeometryError::UnsupportedFormat {
            file: "--format".into(),
            message: format!("unknown point-cloud format '{name}' (expected ply, pcd, xyz or csv)"),
        })
    }

    fn parse_name(name: &str) -> Option<Self> {
        match name {
            "ply" => Some(Self::Ply),
            "pcd" => Some(Self::Pcd),
            "xyz" | "txt" => Some(Self::Xyz),
            "csv" => Some(Self::Csv),
            _ => None,
        }
    }
}

impl MeshFormat {
    /// The format named by a path's extension (`ply`, `obj`, `stl`; any case).
    ///
    /// ```
    /// use dexplan_geometry::io::MeshFormat;
    /// use std::path::Path;
    /// assert_eq!(MeshFormat::from_path(Path::new("link.STL")).unwrap(), MeshFormat::Stl);
    /// assert!(MeshFormat::from_path(Path::new("link.dae")).is_err());
    /// ```
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = extension(path).unwrap_or_default();
        Self::parse_name(&ext).ok_or_else(|| GeometryError::UnsupportedFormat {
            file: path.display().to_string(),
            message: format!("unknown mesh extension '{ext}' (expected .ply, .obj or .stl)"),
        })
    }

    /// The format with a given name, e.g. from a `--format` option (`ply`, `obj`, `stl`; any case).
    pub fn from_name(name: &str) -> Result<Self> {
        Self::parse_name(&name.to_ascii_lowercase()).ok_or_else(|| GeometryError::UnsupportedFormat {
            file: "--format".into(),
            message: format!("unknown mesh format '{name}' (expected ply, obj or stl)"),
        })
    }

    fn parse_name(name: &str) -> Option<Self> {
        match name {
            "ply" => Some(Self::Ply),
            "obj" => Some(Self::Obj),
            "stl" => Some(Self::Stl),
            _ => None,
        }
    }
}

fn read_file(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| GeometryError::io(path.display().to_string(), &e))
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|e| GeometryError::io(path.display().to_string(), &e))
}

/// Reads a point cloud, choosing the format by extension. `.obj` and `.stl`
/// files (and PLY files with faces) are read as their vertices.
pub fn read_cloud(path: &Path) -> Result<PointCloud> {
    match CloudFormat::from_path(path) {
        Ok(format) => read_cloud_as(path, format),
        Err(err) => match MeshFormat::from_path(path) {
            Ok(format) => {
                let bytes = read_file(path)?;
                let name = path.display().to_string();
                raw_mesh(&bytes, format, &name).and_then(|raw| into_cloud(raw, &name))
            }
            Err(_) => Err(err),
        },
    }
}

/// Reads a point cloud in the given format, whatever the extension.
pub fn read_cloud_as(path: &Path, format: CloudFormat) -> Result<PointCloud> {
    read_cloud_bytes(&read_file(path)?, format, &path.display().to_string())
}

/// Parses a point cloud from bytes; `name_for_errors` stands for the file in error messages.
///
/// ```
/// use dexplan_geometry::io::{read_cloud_bytes, CloudFormat};
/// let c = read_cloud_bytes(b"# x y z\n0 0 0\n1 2 3\n", CloudFormat::Xyz, "<memory>").unwrap();
/// assert_eq!(c.len(), 2);
/// assert_eq!(c.points()[1].z, 3.0);
/// let e = read_cloud_bytes(b"1 2 nan\n", CloudFormat::Xyz, "a.xyz").unwrap_err();
/// assert!(e.to_string().contains("point 0"));
/// ```
pub fn read_cloud_bytes(bytes: &[u8], format: CloudFormat, name_for_errors: &str) -> Result<PointCloud> {
    let origin = Origin::file(name_for_errors);
    let raw = match format {
        CloudFormat::Ply => ply::read(bytes, &origin)?,
        CloudFormat::Pcd => pcd::read(bytes, &origin)?,
        CloudFormat::Xyz => xyz::read(bytes, &origin, false)?,
        CloudFormat::Csv => xyz::read(bytes, &origin, true)?,
    };
    into_cloud(raw, name_for_errors)
}

/// Writes a point cloud, choosing the format by extension, with default
/// [`WriteOptions`] (binary little-endian PLY, binary PCD, `f64` values).
/// Creates or overwrites `path`.
pub fn write_cloud(path: &Path, cloud: &PointCloud) -> Result<()> {
    write_cloud_as(path, cloud, CloudFormat::from_path(path)?, &WriteOptions::default())
}

/// Writes a point cloud in the given format and encoding. Creates or overwrites `path`.
pub fn write_cloud_as(
    path: &Path,
    cloud: &PointCloud,
    format: CloudFormat,
    options: &WriteOptions,
) -> Result<()> {
    write_file(path, &write_cloud_bytes(cloud, format, options))
}

/// Encodes a point cloud in the given format and encoding.
///
/// ```
/// use dexplan_geometry::io::{read_cloud_bytes, write_cloud_bytes, CloudFormat, WriteOptions};
/// use dexplan_geometry::PointCloud;
/// use nalgebra::Point3;
/// let c = PointCloud::new(vec![Point3::new(0.1, 0.2, 0.3)]).unwrap();
/// let bytes = write_cloud_bytes(&c, CloudFormat::Pcd, &WriteOptions::default());
/// assert_eq!(read_cloud_bytes(&bytes, CloudFormat::Pcd, "<memory>").unwrap(), c);
/// ```
pub fn write_cloud_bytes(cloud: &PointCloud, format: CloudFormat, options: &WriteOptions) -> Vec<u8> {
    match format {
        CloudFormat::Ply => ply::write(cloud.points(), cloud.normals(), None, options.ply, options.precision),
        CloudFormat::Pcd => pcd::write(cloud, options.pcd, options.precision),
        CloudFormat::Xyz => xyz::write(cloud, false),
        CloudFormat::Csv => xyz::write(cloud, true),
    }
}

/// Reads a triangle mesh, choosing the format by extension.
pub fn read_mesh(path: &Path) -> Result<Mesh> {
    read_mesh_as(path, MeshFormat::from_path(path)?)
}

/// Reads a triangle mesh in the given format, whatever the extension.
pub fn read_mesh_as(path: &Path, format: MeshFormat) -> Result<Mesh> {
    read_mesh_bytes(&read_file(path)?, format, &path.display().to_string())
}

/// Parses a triangle mesh from bytes; `name_for_errors` stands for the file in error messages.
///
/// ```
/// use dexplan_geometry::io::{read_mesh_bytes, MeshFormat};
/// let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
/// let m = read_mesh_bytes(obj, MeshFormat::Obj, "quad.obj").unwrap();
/// assert_eq!(m.num_triangles(), 2);
/// assert!((m.surface_area() - 1.0).abs() < 1e-12);
/// ```
pub fn read_mesh_bytes(bytes: &[u8], format: MeshFormat, name_for_errors: &str) -> Result<Mesh> {
    let raw = raw_mesh(bytes, format, name_for_errors)?;
    let origin = Origin::file(name_for_errors);
    check_points(&raw.points, &origin)?;
    let Some(triangles) = raw.triangles else {
        return Err(GeometryError::parse(
            &origin,
            "PLY file has no 'face' element with a 'vertex_indices' list: it is a point cloud, not a mesh \
             (read it as a cloud)",
        ));
    };
    Mesh::new(raw.points, triangles).map_err(|e| GeometryError::parse(&origin, e.to_string()))
}

fn raw_mesh(bytes: &[u8], format: MeshFormat, name: &str) -> Result<RawGeometry> {
    let origin = Origin::file(name);
    match format {
        MeshFormat::Ply => ply::read(bytes, &origin),
        MeshFormat::Obj => obj::read(bytes, &origin),
        MeshFormat::Stl => stl::read(bytes, &origin),
    }
}

/// Writes a triangle mesh, choosing the format by extension, with default
/// [`WriteOptions`] (binary PLY / binary STL). Creates or overwrites `path`.
pub fn write_mesh(path: &Path, mesh: &Mesh) -> Result<()> {
    write_mesh_as(path, mesh, MeshFormat::from_path(path)?, &WriteOptions::default())
}

/// Writes a triangle mesh in the given format and encoding. Creates or overwrites `path`.
pub fn write_mesh_as(path: &Path, mesh: &Mesh, format: MeshFormat, options: &WriteOptions) -> Result<()> {
    write_file(path, &write_mesh_bytes(mesh, format, options))
}

/// Encodes a triangle mesh in the given format and encoding.
pub fn write_mesh_bytes(mesh: &Mesh, format: MeshFormat, options: &WriteOptions) -> Vec<u8> {
    match format {
        MeshFormat::Ply => {
            ply::write(mesh.vertices(), None, Some(mesh.triangles()), options.ply, options.precision)
        }
        MeshFormat::Obj => obj::write(mesh),
        MeshFormat::Stl => stl::write(mesh, options.stl),
    }
}

fn check_points(points: &[Point3<f64>], origin: &Origin) -> Result<()> {
    match points.iter().position(|p| !p.coords.iter().all(|v| v.is_finite())) {
        Some(i) => text::check_point(origin, i, [points[i].x, points[i].y, points[i].z]),
        None => Ok(()),
    }
}

/// Validates a reader's result as a cloud: finite points, non-zero finite normals.
fn into_cloud(raw: RawGeometry, name: &str) -> Result<PointCloud> {
    let origin = Origin::file(name);
    check_points(&raw.points, &origin)?;
    let cloud = match raw.normals {
        Some(normals) => {
            // Cheap screen first; the detailed check only runs to name the bad normal.
            let bad = |n: &Vector3<f64>| {
                let s = n.norm_squared();
                !(s.is_finite() && s >= 1e-24)
            };
            if let Some(i) = normals.iter().position(bad) {
                let n = normals[i];
                text::check_normal(&origin, i, [n.x, n.y, n.z])?;
            }
            PointCloud::with_normals(raw.points, normals)
        }
        None => PointCloud::new(raw.points),
    };
    cloud.map_err(|e| GeometryError::parse(&origin, e.to_string()))
}
