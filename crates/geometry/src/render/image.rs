//! `RgbImage`: an 8-bit RGB picture with a depth buffer for z-buffered
//! drawing of discs and line segments, tiling into grids, and PNG output
//! (through the camera module's PNG writer).

use std::path::Path;

use crate::camera::{MAX_IMAGE_SIDE, write_png};
use crate::error::{GeometryError, Result};

/// An RGB image with a per-pixel depth buffer (`+inf` where nothing was drawn).
#[derive(Debug, Clone, PartialEq)]
pub struct RgbImage {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
    depth: Vec<f32>,
}

impl RgbImage {
    /// A `width x height` image filled with `background`. Fails for an empty
    /// or oversized (> 16384 pixels per side) image.
    pub fn new(width: u32, height: u32, background: [u8; 3]) -> Result<Self> {
        if width == 0 || height == 0 || width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
            return Err(GeometryError::invalid(format!(
                "image size must be 1..={MAX_IMAGE_SIDE} pixels per side, got {width} x {height}"
            )));
        }
        let n = width as usize * height as usize;
        Ok(Self { width, height, rgb: background.repeat(n), depth: vec![f32::INFINITY; n] })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Row-major RGB bytes.
    pub fn rgb(&self) -> &[u8] {
        &self.rgb
    }

    /// Colour at `(col, row)`, `None` outside the image.
    pub fn pixel(&self, col: u32, row: u32) -> Option<[u8; 3]> {
        (col < self.width && row < self.height).then(|| {
            let i = 3 * (row as usize * self.width as usize + col as usize);
            [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
        })
    }

    /// Depth drawn at `(col, row)`, `None` where nothing was drawn or outside the image.
    pub fn depth_at(&self, col: u32, row: u32) -> Option<f32> {
        (col < self.width && row < self.height)
            .then(|| self.depth[row as usize * self.width as usize + col as usize])
            .filter(|d| d.is_finite())
    }

    /// Number of distinct colours (1 for a blank image).
    pub fn distinct_colors(&self) -> usize {
        let mut c: Vec<[u8; 3]> = self.rgb.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
        c.sort_unstable();
        c.dedup();
        c.len()
    }

    /// Writes pixel `i` if `depth` is nearer than what is there (or always, with `on_top`).
    fn put(&mut self, i: usize, depth: f32, color: [u8; 3], on_top: bool) {
        if on_top || depth < self.depth[i] {
            if !on_top {
                self.depth[i] = depth;
            }
            self.rgb[3 * i..3 * i + 3].copy_from_slice(&color);
        }
    }

    /// Draws a disc of `radius` pixels centred at image coordinates `(u, v)`
    /// (pixel centres at integers) at `depth`, z-buffered unless `on_top`.
    /// A radius below 0.5 still covers the nearest pixel.
    pub fn disc(&mut self, u: f64, v: f64, depth: f32, radius: f64, color: [u8; 3], on_top: bool) {
        if !(u.is_finite() && v.is_finite() && radius.is_finite()) {
            return;
        }
        let r = radius.max(0.5);
        let (w, h) = (self.width as i64, self.height as i64);
        let c0 = ((u - r).ceil() as i64).max(0);
        let c1 = ((u + r).floor() as i64).min(w - 1);
        let r0 = ((v - r).ceil() as i64).max(0);
        let r1 = ((v + r).floor() as i64).min(h - 1);
        if radius < 0.5 {
            let (c, rr) = (u.round() as i64, v.round() as i64);
            if (0..w).contains(&c) && (0..h).contains(&rr) {
                self.put((rr * w + c) as usize, depth, color, on_top);
            }
            return;
        }
        for row in r0..=r1 {
            for col in c0..=c1 {
                let (du, dv) = (col as f64 - u, row as f64 - v);
                if du * du + dv * dv <= r * r {
                    self.put((row * w + col) as usize, depth, color, on_top);
                }
            }
        }
    }

    /// Draws a segment between image points `(u, v, depth)` of `width` pixels
    /// (at least 1.5, so diagonal lines stay connected), depth interpolated
    /// linearly, z-buffered unless `on_top`.
    pub fn segment(
        &mut self,
        a: (f64, f64, f32),
        b: (f64, f64, f32),
        width: f64,
        color: [u8; 3],
        on_top: bool,
    ) {
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        if !len.is_finite() {
            return;
        }
        // Half-pixel steps; callers clip to the view, but cap the count anyway.
        let steps = ((2.0 * len).ceil() as usize).clamp(1, 8 * (self.width + self.height) as usize);
        let radius = (width / 2.0).max(0.75);
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let depth = a.2 + (b.2 - a.2) * t as f32;
            self.disc(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t, depth, radius, color, on_top);
        }
    }

    /// Tiles equally sized `panels` into a grid of `columns` columns (rows as
    /// needed) separated by `gap` pixels of `background`. Fails for no panels,
    /// zero columns or panels of different sizes.
    pub fn grid(panels: &[RgbImage], columns: usize, gap: u32, background: [u8; 3]) -> Result<Self> {
        let Some(first) = panels.first() else {
            return Err(GeometryError::invalid("cannot tile an empty list of panels"));
        };
        if columns == 0 {
            return Err(GeometryError::invalid("a grid needs at least one column"));
        }
        if let Some(p) = panels.iter().find(|p| (p.width, p.height) != (first.width, first.height)) {
            return Err(GeometryError::invalid(format!(
                "grid panels must have one size: {} x {} and {} x {}",
                first.width, first.height, p.width, p.height
            )));
        }
        let cols = columns.min(panels.len());
        let rows = panels.len().div_ceil(cols);
        let side =
            |n: usize, s: u32| (n as u64 * s as u64 + (n as u64 - 1) * gap as u64).min(u32::MAX as u64);
        let mut out = Self::new(side(cols, first.width) as u32, side(rows, first.height) as u32, background)?;
        for (k, p) in panels.iter().enumerate() {
            let x0 = (k % cols) * (first.width + gap) as usize;
            let y0 = (k / cols) * (first.height + gap) as usize;
            for row in 0..p.height as usize {
                let src = 3 * row * p.width as usize;
                let dst = 3 * ((y0 + row) * out.width as usize + x0);
                out.rgb[dst..dst + 3 * p.width as usize]
                    .copy_from_slice(&p.rgb[src..src + 3 * p.width as usize]);
                let (sd, dd) = (row * p.width as usize, (y0 + row) * out.width as usize + x0);
                out.depth[dd..dd + p.width as usize].copy_from_slice(&p.depth[sd..sd + p.width as usize]);
            }
        }
        Ok(out)
    }

    /// Writes an 8-bit RGB PNG; errors name the file.
    pub fn write_png(&self, path: impl AsRef<Path>) -> Result<()> {
        write_png(
            path.as_ref(),
            self.width,
            self.height,
            png::ColorType::Rgb,
            png::BitDepth::Eight,
            &self.rgb,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RED: [u8; 3] = [255, 0, 0];
    const BLUE: [u8; 3] = [0, 0, 255];

    #[test]
    fn z_buffer_keeps_the_nearer_colour_in_either_order() {
        for near_first in [true, false] {
            let mut img = RgbImage::new(9, 9, [0; 3]).unwrap();
            let draws = [(1.0f32, RED), (2.0, BLUE)];
            let order: Vec<_> =
                if near_first { draws.to_vec() } else { draws.iter().rev().copied().collect() };
            for (d, c) in order {
                img.disc(4.0, 4.0, d, 2.0, c, false);
            }
            assert_eq!(img.pixel(4, 4), Some(RED));
            assert_eq!(img.depth_at(4, 4), Some(1.0));
        }
        let mut img = RgbImage::new(9, 9, [0; 3]).unwrap();
        img.disc(4.0, 4.0, 1.0, 2.0, RED, false);
        img.disc(4.0, 4.0, 5.0, 1.0, BLUE, true);
        assert_eq!(img.pixel(4, 4), Some(BLUE), "on_top ignores depth");
        assert_eq!(img.pixel(4, 6), Some(RED));
    }

    #[test]
    fn disc_covers_its_radius_only() {
        let mut img = RgbImage::new(11, 11, [0; 3]).unwrap();
        img.disc(5.0, 5.0, 1.0, 2.0, RED, false);
        assert_eq!(img.pixel(7, 5), Some(RED));
        assert_eq!(img.pixel(5, 3), Some(RED));
        assert_eq!(img.pixel(7, 7), Some([0; 3]), "corner at distance 2.83 > 2");
        assert_eq!(img.pixel(8, 5), Some([0; 3]));
        // Off-image discs are clipped, not a panic.
        img.disc(-50.0, 1e9, 1.0, 3.0, RED, false);
        img.disc(f64::NAN, 0.0, 1.0, 3.0, RED, false);
    }

    #[test]
    fn segment_interpolates_depth() {
        let mut img = RgbImage::new(21, 3, [0; 3]).unwrap();
        img.segment((0.0, 1.0, 1.0), (20.0, 1.0, 3.0), 1.0, RED, false);
        assert_eq!(img.pixel(10, 1), Some(RED));
        assert!((img.depth_at(10, 1).unwrap() - 2.0).abs() < 0.06);
        assert_eq!(img.pixel(10, 0), Some([0; 3]), "a thin line is one pixel wide");
        // A diagonal line leaves no gaps.
        let mut img = RgbImage::new(20, 20, [0; 3]).unwrap();
        img.segment((0.0, 0.0, 1.0), (19.0, 13.0, 1.0), 1.0, RED, false);
        for col in 0..20 {
            assert!((0..20).any(|row| img.pixel(col, row) == Some(RED)), "column {col}");
        }
    }

    #[test]
    fn grid_places_panels_row_major() {
        let mut a = RgbImage::new(4, 3, [0; 3]).unwrap();
        a.disc(0.0, 0.0, 1.0, 0.4, RED, false);
        let b = RgbImage::new(4, 3, [9; 3]).unwrap();
        let g = RgbImage::grid(&[a.clone(), b.clone(), a], 2, 1, [255; 3]).unwrap();
        assert_eq!((g.width(), g.height()), (9, 7));
        assert_eq!(g.pixel(0, 0), Some(RED));
        assert_eq!(g.pixel(4, 0), Some([255; 3]), "gap");
        assert_eq!(g.pixel(5, 0), Some([9; 3]));
        assert_eq!(g.pixel(0, 4), Some(RED), "third panel starts the second row");
        assert_eq!(g.pixel(5, 4), Some([255; 3]), "empty cell keeps the background");
        assert!(RgbImage::grid(&[], 2, 1, [0; 3]).is_err());
        assert!(RgbImage::grid(&[b.clone(), RgbImage::new(2, 2, [0; 3]).unwrap()], 2, 0, [0; 3]).is_err());
        assert!(RgbImage::grid(&[b], 0, 0, [0; 3]).is_err());
        assert!(RgbImage::new(0, 5, [0; 3]).is_err());
    }
}
