//! `DepthImage`: a row-major depth map in metres, its back-projection to a
//! point cloud, and PNG export/import.
//!
//! Convention: a depth of `0.0` means "no return" (nothing in range, or off
//! the object); valid depths are finite and positive. There are no NaNs, so
//! images compare, hash and serialise simply, and `0` is also what 16-bit
//! RealSense/Kinect depth PNGs store for missing data. `write_png16` writes
//! depth in millimetres by default (`units_per_metre = 1000`); `write_png_jet`
//! writes the jet colormap of the thesis' depth renderings (ch. 3, Fig. 3.3),
//! normalised over the valid pixels, black where there is no return.

use std::fs::File;
use std::io::{BufReader, BufWriter};
use std::path::Path;

use nalgebra::Isometry3;

use super::intrinsics::Intrinsics;
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};

/// A depth image (metres along the optical axis; `0` = no return).
#[derive(Debug, Clone, PartialEq)]
pub struct DepthImage {
    width: u32,
    height: u32,
    depth: Vec<f32>,
}

impl DepthImage {
    /// An image from row-major depths. Fails if the length is not
    /// `width * height` or a value is negative or not finite.
    pub fn new(width: u32, height: u32, depth: Vec<f32>) -> Result<Self> {
        if depth.len() != width as usize * height as usize {
            return Err(GeometryError::invalid(format!(
                "depth image of {width} x {height} needs {} values, got {}",
                width as usize * height as usize,
                depth.len()
            )));
        }
        if let Some(i) = depth.iter().position(|d| !(d.is_finite() && *d >= 0.0)) {
            return Err(GeometryError::invalid(format!(
                "depth value {} at pixel {i} is not a finite non-negative number (use 0 for no return)",
                depth[i]
            )));
        }
        Ok(Self { width, height, depth })
    }

    /// Internal constructor for depths already known to be valid.
    pub(crate) fn from_valid_parts(width: u32, height: u32, depth: Vec<f32>) -> Self {
        debug_assert_eq!(depth.len(), width as usize * height as usize);
        Self { width, height, depth }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Row-major depths (m), `0` where there is no return.
    pub fn depth(&self) -> &[f32] {
        &self.depth
    }

    /// Depth at `(col, row)`, `None` for no return or outside the image.
    pub fn get(&self, col: u32, row: u32) -> Option<f32> {
        if col >= self.width || row >= self.height {
            return None;
        }
        let d = self.depth[row as usize * self.width as usize + col as usize];
        (d > 0.0).then_some(d)
    }

    /// Number of pixels with a return.
    pub fn num_valid(&self) -> usize {
        self.depth.iter().filter(|d| **d > 0.0).count()
    }

    /// Smallest and largest valid depth, `None` if there is none.
    pub fn valid_range(&self) -> Option<(f32, f32)> {
        self.depth.iter().filter(|d| **d > 0.0).fold(None, |acc, &d| match acc {
            None => Some((d, d)),
            Some((lo, hi)) => Some((lo.min(d), hi.max(d))),
        })
    }

    /// Replaces each valid depth `z` at index `i` by `f(i, z)` (in row-major
    /// order), or by no return where `f` gives `None`. Results that are not
    /// finite and positive become no returns too.
    pub(crate) fn map_valid(&mut self, mut f: impl FnMut(usize, f64) -> Option<f64>) {
        for (i, d) in self.depth.iter_mut().enumerate() {
            if *d > 0.0 {
                *d = match f(i, f64::from(*d)) {
                    Some(z) if z.is_finite() && z as f32 > 0.0 => z as f32,
                    _ => 0.0,
                };
            }
        }
    }

    /// Back-projects every valid pixel (row-major order) to a world-frame
    /// point through `intrinsics` and the camera pose `world_from_camera`.
    /// Fails if the intrinsics are invalid or of another image size.
    pub fn to_cloud(
        &self,
        intrinsics: &Intrinsics,
        world_from_camera: &Isometry3<f64>,
    ) -> Result<PointCloud> {
        intrinsics.validate()?;
        if intrinsics.width != self.width || intrinsics.height != self.height {
            return Err(GeometryError::invalid(format!(
                "intrinsics are for {} x {} images but the depth image is {} x {}",
                intrinsics.width, intrinsics.height, self.width, self.height
            )));
        }
        let w = self.width as usize;
        let points = (self.depth.iter().enumerate())
            .filter(|(_, d)| **d > 0.0)
            .map(|(i, d)| {
                let p = intrinsics.back_project((i % w) as f64, (i / w) as f64, f64::from(*d));
                world_from_camera * p
            })
            .collect();
        PointCloud::new(points)
    }

    /// Writes a 16-bit grayscale PNG of `round(depth * units_per_metre)`
    /// (`1000` = millimetres, the RealSense/Kinect convention; `0` = no
    /// return). Fails, naming the file, on I/O errors, a bad scale, or a depth
    /// that does not fit 16 bits at this scale.
    pub fn write_png16(&self, path: impl AsRef<Path>, units_per_metre: f64) -> Result<()> {
        let path = path.as_ref();
        let name = path.display().to_string();
        if !(units_per_metre > 0.0 && units_per_metre.is_finite()) {
            return Err(GeometryError::invalid(format!(
                "{name}: depth scale must be positive and finite, got {units_per_metre}"
            )));
        }
        let mut data = Vec::with_capacity(2 * self.depth.len());
        for (i, &d) in self.depth.iter().enumerate() {
            let v = (f64::from(d) * units_per_metre).round();
            if v > f64::from(u16::MAX) {
                return Err(GeometryError::invalid(format!(
                    "{name}: depth {d} m at pixel {i} does not fit 16 bits at {units_per_metre} units per metre"
                )));
            }
            data.extend_from_slice(&(v as u16).to_be_bytes());
        }
        write_png(path, self.width, self.height, png::ColorType::Grayscale, png::BitDepth::Sixteen, &data)
    }

    /// Reads a 16-bit grayscale depth PNG written with `units_per_metre`
    /// units per metre (`1000` for millimetres); `0` stays "no return".
    pub fn read_png16(path: impl AsRef<Path>, units_per_metre: f64) -> Result<Self> {
        let path = path.as_ref();
        let name = path.display().to_string();
        if !(units_per_metre > 0.0 && units_per_metre.is_finite()) {
            return Err(GeometryError::invalid(format!(
                "{name}: depth scale must be positive and finite, got {units_per_metre}"
            )));
        }
        let file = File::open(path).map_err(|e| GeometryError::io(&name, &e))?;
        let bad = |e: png::DecodingError| GeometryError::UnsupportedFormat {
            file: name.clone(),
            message: format!("not a readable PNG: {e}"),
        };
        let mut reader = png::Decoder::new(BufReader::new(file)).read_info().map_err(bad)?;
        let (color, bits) = reader.output_color_type();
        if color != png::ColorType::Grayscale || bits != png::BitDepth::Sixteen {
            return Err(GeometryError::UnsupportedFormat {
                file: name,
                message: format!("depth PNGs must be 16-bit grayscale, this one is {color:?} with {bits:?}"),
            });
        }
        let size = reader.output_buffer_size().ok_or_else(|| GeometryError::UnsupportedFormat {
            file: name.clone(),
            message: "image too large".into(),
        })?;
        let mut buf = vec![0; size];
        let info = reader.next_frame(&mut buf).map_err(bad)?;
        let (width, height) = (info.width, info.height);
        let depth = buf[..info.buffer_size()]
            .chunks_exact(2)
            .map(|b| (f64::from(u16::from_be_bytes([b[0], b[1]])) / units_per_metre) as f32)
            .collect();
        Ok(Self { width, height, depth })
    }

    /// Writes an 8-bit RGB PNG of the jet colormap of depth, normalised over
    /// the valid pixels (near = blue, far = red; one depth only = green),
    /// black where there is no return.
    pub fn write_png_jet(&self, path: impl AsRef<Path>) -> Result<()> {
        let range = self.valid_range();
        let mut data = Vec::with_capacity(3 * self.depth.len());
        for &d in &self.depth {
            let rgb = match range {
                Some((lo, hi)) if d > 0.0 => {
                    let t = if hi > lo { f64::from((d - lo) / (hi - lo)) } else { 0.5 };
                    jet(t)
                }
                _ => [0, 0, 0],
            };
            data.extend_from_slice(&rgb);
        }
        write_png(path.as_ref(), self.width, self.height, png::ColorType::Rgb, png::BitDepth::Eight, &data)
    }
}

/// The jet colormap at `t` in `[0, 1]` (blue - cyan - yellow - red).
pub fn jet(t: f64) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0);
    let channel = |c: f64| ((1.5 - (4.0 * t - c).abs()).clamp(0.0, 1.0) * 255.0).round() as u8;
    [channel(3.0), channel(2.0), channel(1.0)]
}

pub(crate) fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    color: png::ColorType,
    depth: png::BitDepth,
    data: &[u8],
) -> Result<()> {
    let name = path.display().to_string();
    if width == 0 || height == 0 {
        return Err(GeometryError::invalid(format!(
            "{name}: cannot write an empty {width} x {height} image"
        )));
    }
    let file = File::create(path).map_err(|e| GeometryError::io(&name, &e))?;
    let encode_err = |e: png::EncodingError| GeometryError::Io { file: name.clone(), message: e.to_string() };
    let mut encoder = png::Encoder::new(BufWriter::new(file), width, height);
    encoder.set_color(color);
    encoder.set_depth(depth);
    let mut writer = encoder.write_header().map_err(encode_err)?;
    writer.write_image_data(data).map_err(encode_err)?;
    writer.finish().map_err(encode_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jet_endpoints() {
        assert_eq!(jet(0.0), [0, 0, 128]);
        assert_eq!(jet(1.0), [128, 0, 0]);
        assert_eq!(jet(0.5), [128, 255, 128]);
    }

    #[test]
    fn construction_checks_values() {
        assert!(DepthImage::new(2, 2, vec![0.0; 3]).is_err());
        assert!(DepthImage::new(2, 1, vec![0.5, f32::NAN]).is_err());
        assert!(DepthImage::new(2, 1, vec![0.5, -1.0]).is_err());
        let img = DepthImage::new(2, 1, vec![0.5, 0.0]).unwrap();
        assert_eq!((img.get(0, 0), img.get(1, 0), img.get(2, 0)), (Some(0.5), None, None));
        assert_eq!(img.valid_range(), Some((0.5, 0.5)));
    }
}
