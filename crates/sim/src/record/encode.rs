//! Conversion of the nalgebra-typed messages to Foxglove JSON, with the
//! time split `{sec, nsec}`, poses as `{position, orientation}`, packed
//! little-endian point-cloud bytes and their base64 text.

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use serde_json::{Value, json};

use super::message::{
    Arrow, Cube, FrameTransform, Line, LineType, LogLevel, Rgba, SceneEntity, Sphere, Text, Triangles,
};

/// Nanoseconds in a second.
const NS: u64 = 1_000_000_000;

/// Foxglove `NumericType` code of FLOAT32.
const FLOAT32: u8 = 7;
/// Foxglove `NumericType` code of UINT8.
const UINT8: u8 = 1;

/// JSON builder that remembers the first non-finite number it was given
/// (serde_json would silently write `null`).
#[derive(Debug, Default)]
pub(crate) struct Enc {
    /// Field of the first non-finite value, if any.
    pub(crate) bad: Option<&'static str>,
}

impl Enc {
    fn num(&mut self, x: f64, what: &'static str) -> Value {
        if !x.is_finite() && self.bad.is_none() {
            self.bad = Some(what);
        }
        json!(x)
    }

    fn vec3(&mut self, v: &Vector3<f64>, what: &'static str) -> Value {
        json!({ "x": self.num(v.x, what), "y": self.num(v.y, what), "z": self.num(v.z, what) })
    }

    fn point(&mut self, p: &Point3<f64>, what: &'static str) -> Value {
        self.vec3(&p.coords, what)
    }

    fn quat(&mut self, q: &UnitQuaternion<f64>, what: &'static str) -> Value {
        let q = q.as_ref();
        json!({
            "x": self.num(q.i, what), "y": self.num(q.j, what),
            "z": self.num(q.k, what), "w": self.num(q.w, what)
        })
    }

    fn pose(&mut self, p: &Isometry3<f64>, what: &'static str) -> Value {
        json!({
            "position": self.vec3(&p.translation.vector, what),
            "orientation": self.quat(&p.rotation, what)
        })
    }

    fn color(&mut self, c: &Rgba) -> Value {
        json!({
            "r": self.num(c.r, "color"), "g": self.num(c.g, "color"),
            "b": self.num(c.b, "color"), "a": self.num(c.a, "color")
        })
    }

    fn colors(&mut self, c: &[Rgba]) -> Value {
        Value::Array(c.iter().map(|c| self.color(c)).collect())
    }

    fn points(&mut self, p: &[Point3<f64>], what: &'static str) -> Value {
        Value::Array(p.iter().map(|p| self.point(p, what)).collect())
    }

    /// A `foxglove.FrameTransforms` message.
    pub(crate) fn frame_transforms(&mut self, time_ns: u64, transforms: &[FrameTransform]) -> Value {
        let list: Vec<Value> = transforms
            .iter()
            .map(|t| {
                json!({
                    "timestamp": time(time_ns),
                    "parent_frame_id": t.parent,
                    "child_frame_id": t.child,
                    "translation": self.vec3(&t.parent_from_child.translation.vector, "translation"),
                    "rotation": self.quat(&t.parent_from_child.rotation, "rotation")
                })
            })
            .collect();
        json!({ "transforms": list })
    }

    /// A `foxglove.SceneUpdate` message adding (or replacing) `entities`.
    pub(crate) fn scene_update(&mut self, time_ns: u64, entities: &[SceneEntity]) -> Value {
        let list: Vec<Value> = entities.iter().map(|e| self.entity(time_ns, e)).collect();
        json!({ "deletions": [], "entities": list })
    }

    /// A `foxglove.SceneUpdate` message deleting every entity on its topic.
    pub(crate) fn scene_clear(time_ns: u64) -> Value {
        json!({ "deletions": [{ "timestamp": time(time_ns), "type": 1, "id": "" }], "entities": [] })
    }

    fn entity(&mut self, time_ns: u64, e: &SceneEntity) -> Value {
        let lifetime = match e.lifetime {
            None => json!({ "sec": 0, "nsec": 0 }),
            Some(s) => {
                if !(s.is_finite() && s >= 0.0) && self.bad.is_none() {
                    self.bad = Some("lifetime");
                }
                duration(s)
            }
        };
        let metadata: Vec<Value> = e.metadata.iter().map(|(k, v)| json!({ "key": k, "value": v })).collect();
        json!({
            "timestamp": time(time_ns),
            "frame_id": e.frame_id,
            "id": e.id,
            "lifetime": lifetime,
            "frame_locked": e.frame_locked,
            "metadata": metadata,
            "arrows": e.arrows.iter().map(|a| self.arrow(a)).collect::<Vec<_>>(),
            "cubes": e.cubes.iter().map(|c| self.cube(c)).collect::<Vec<_>>(),
            "spheres": e.spheres.iter().map(|s| self.sphere(s)).collect::<Vec<_>>(),
            "cylinders": [],
            "lines": e.lines.iter().map(|l| self.line(l)).collect::<Vec<_>>(),
            "triangles": e.triangles.iter().map(|t| self.triangles(t)).collect::<Vec<_>>(),
            "texts": e.texts.iter().map(|t| self.text(t)).collect::<Vec<_>>(),
            "models": []
        })
    }

    fn cube(&mut self, c: &Cube) -> Value {
        json!({ "pose": self.pose(&c.pose, "cube pose"), "size": self.vec3(&c.size, "cube size"), "color": self.color(&c.color) })
    }

    fn sphere(&mut self, s: &Sphere) -> Value {
        json!({ "pose": self.pose(&s.pose, "sphere pose"), "size": self.vec3(&s.size, "sphere size"), "color": self.color(&s.color) })
    }

    fn arrow(&mut self, a: &Arrow) -> Value {
        json!({
            "pose": self.pose(&a.pose, "arrow pose"),
            "shaft_length": self.num(a.shaft_length, "arrow shaft_length"),
            "shaft_diameter": self.num(a.shaft_diameter, "arrow shaft_diameter"),
            "head_length": self.num(a.head_length, "arrow head_length"),
            "head_diameter": self.num(a.head_diameter, "arrow head_diameter"),
            "color": self.color(&a.color)
        })
    }

    fn line(&mut self, l: &Line) -> Value {
        let kind = match l.kind {
            LineType::Strip => 0,
            LineType::Loop => 1,
            LineType::List => 2,
        };
        json!({
            "type": kind,
            "pose": self.pose(&l.pose, "line pose"),
            "thickness": self.num(l.thickness, "line thickness"),
            "scale_invariant": l.scale_invariant,
            "points": self.points(&l.points, "line points"),
            "color": self.color(&l.color),
            "colors": l.colors.as_deref().map(|c| self.colors(c)).unwrap_or_else(|| json!([])),
            "indices": []
        })
    }

    fn triangles(&mut self, t: &Triangles) -> Value {
        json!({
            "pose": self.pose(&t.pose, "triangles pose"),
            "points": self.points(&t.points, "triangle points"),
            "color": self.color(&t.color),
            "colors": t.colors.as_deref().map(|c| self.colors(c)).unwrap_or_else(|| json!([])),
            "indices": []
        })
    }

    fn text(&mut self, t: &Text) -> Value {
        json!({
            "pose": self.pose(&Isometry3::translation(t.position.x, t.position.y, t.position.z), "text position"),
            "billboard": true,
            "font_size": self.num(t.font_size, "text font_size"),
            "scale_invariant": true,
            "color": self.color(&t.color),
            "text": t.text
        })
    }

    /// A `foxglove.PointCloud` message: float32 x, y, z (+ uint8 red, green, blue, alpha).
    pub(crate) fn point_cloud(
        &mut self,
        time_ns: u64,
        frame_id: &str,
        points: &[Point3<f64>],
        colors: Option<&[Rgba]>,
    ) -> Value {
        let stride = if colors.is_some() { 16 } else { 12 };
        let mut data = Vec::with_capacity(points.len() * stride);
        for (i, p) in points.iter().enumerate() {
            for c in p.coords.iter() {
                if !c.is_finite() && self.bad.is_none() {
                    self.bad = Some("points");
                }
                data.extend_from_slice(&(*c as f32).to_le_bytes());
            }
            if let Some(colors) = colors {
                data.extend_from_slice(&colors[i].to_bytes());
            }
        }
        let mut fields = vec![
            json!({ "name": "x", "offset": 0, "type": FLOAT32 }),
            json!({ "name": "y", "offset": 4, "type": FLOAT32 }),
            json!({ "name": "z", "offset": 8, "type": FLOAT32 }),
        ];
        if colors.is_some() {
            for (k, name) in ["red", "green", "blue", "alpha"].iter().enumerate() {
                fields.push(json!({ "name": name, "offset": 12 + k, "type": UINT8 }));
            }
        }
        json!({
            "timestamp": time(time_ns),
            "frame_id": frame_id,
            "pose": self.pose(&Isometry3::identity(), "pose"),
            "point_stride": stride,
            "fields": fields,
            "data": base64(&data)
        })
    }

    /// A `foxglove.Log` message.
    pub(crate) fn log(time_ns: u64, level: LogLevel, name: &str, message: &str) -> Value {
        json!({
            "timestamp": time(time_ns),
            "level": level.code(),
            "message": message,
            "name": name,
            "file": "",
            "line": 0
        })
    }
}

/// `{sec, nsec}` of a time in nanoseconds.
pub(crate) fn time(ns: u64) -> Value {
    json!({ "sec": ns / NS, "nsec": ns % NS })
}

/// `{sec, nsec}` of a non-negative duration in seconds (invalid values give zero).
fn duration(seconds: f64) -> Value {
    time(seconds_to_ns(seconds).unwrap_or(0))
}

/// Nanoseconds of a time in seconds, or `None` if it is negative, non-finite or too large.
pub(crate) fn seconds_to_ns(t: f64) -> Option<u64> {
    let ns = (t * 1e9).round();
    // u64::MAX as f64 rounds up to 2^64, so compare strictly below it.
    (t.is_finite() && ns >= 0.0 && ns < u64::MAX as f64).then_some(ns as u64)
}

/// Standard base64 (RFC 4648, with padding).
pub(crate) fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), expected, "{input}");
        }
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }

    #[test]
    fn seconds_split_into_sec_and_nsec() {
        assert_eq!(seconds_to_ns(1.5), Some(1_500_000_000));
        assert_eq!(time(1_500_000_001), json!({ "sec": 1, "nsec": 500_000_001 }));
        assert_eq!(seconds_to_ns(-1e-3), None);
        assert_eq!(seconds_to_ns(f64::NAN), None);
        assert_eq!(seconds_to_ns(1e12), None);
        assert_eq!(seconds_to_ns(0.0), Some(0));
    }
}
