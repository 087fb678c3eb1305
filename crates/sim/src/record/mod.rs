//! MCAP recording with Foxglove's JSON schemas, so Foxglove Studio opens a
//! run as-is (docs/architecture.md "Conventions"; issue 6 "MCAP recording of any run").
//!
//! [`McapRecorder`] writes an uncompressed, chunked and indexed MCAP file:
//! one schema per Foxglove message type (`foxglove.FrameTransforms`,
//! `foxglove.SceneUpdate`, `foxglove.PointCloud`, `foxglove.Log`, schema
//! encoding `jsonschema`), one channel per topic (message encoding `json`),
//! log and publish time equal to the message time. Times are seconds since
//! the start of the run (the simulator's clock, or an iteration counter for
//! planner traces). Inputs are nalgebra types; see [`message`] for the
//! primitives of a scene.
//!
//! ```
//! use dexplan_sim::record::{FrameTransform, McapRecorder, SceneEntity, Sphere, Rgba};
//! use nalgebra::{Isometry3, Point3};
//! let mut rec = McapRecorder::new(std::io::Cursor::new(Vec::new())).unwrap();
//! rec.frame_transforms(0.0, &[FrameTransform::new("world", "palm", Isometry3::identity())]).unwrap();
//! let ball = SceneEntity::new("ball", "world").with_sphere(Sphere::at(Point3::origin(), 0.05, Rgba::RED));
//! rec.scene_update(0.1, "/scene", &[ball]).unwrap();
//! rec.point_cloud(0.1, "/cloud", "world", &[Point3::new(0.0, 0.0, 0.1)], None).unwrap();
//! assert_eq!(rec.message_count(), 3);
//! let bytes = rec.finish().unwrap().into_inner();
//! assert!(bytes.starts_with(b"\x89MCAP0\r\n"));
//! ```

mod encode;
mod error;
pub mod message;
pub mod run_log;
pub mod schema;

#[cfg(test)]
mod tests;

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

use nalgebra::Point3;
use serde_json::Value;

pub use error::{RecordError, Result};
pub use message::{
    Arrow, Cube, FrameTransform, Line, LineType, LogLevel, Rgba, SceneEntity, Sphere, Text, Triangles,
};
pub use run_log::{RecordedFrame, RunRecording, write_run};

use encode::{Enc, seconds_to_ns};

/// Topic of [`McapRecorder::frame_transforms`] (Foxglove's conventional `/tf`).
pub const TF_TOPIC: &str = "/tf";
/// Topic of [`McapRecorder::log`].
pub const LOG_TOPIC: &str = "/log";

/// Library string written into the MCAP header.
const LIBRARY: &str = concat!("dexplan-sim ", env!("CARGO_PKG_VERSION"));

/// A writer of Foxglove-compatible MCAP files (see the [module docs](self)).
///
/// Call [`finish`](Self::finish) to write the summary and index; a recorder
/// dropped without it leaves a file that readers must scan linearly.
pub struct McapRecorder<W: Write + Seek> {
    writer: mcap::Writer<W>,
    /// File name used in I/O errors (`<writer>` for a caller-supplied writer).
    path: PathBuf,
    /// Schema id by schema name.
    schemas: HashMap<&'static str, u16>,
    /// Channel id, schema name and next sequence number by topic.
    channels: HashMap<String, Channel>,
    messages: u64,
}

struct Channel {
    id: u16,
    schema: &'static str,
    sequence: u32,
}

impl<W: Write + Seek> std::fmt::Debug for McapRecorder<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapRecorder")
            .field("path", &self.path)
            .field("topics", &self.channels.len())
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

impl McapRecorder<BufWriter<File>> {
    /// Creates (or truncates) the file at `path` and starts a recording.
    ///
    /// # Errors
    /// [`RecordError::Io`] naming the file if it cannot be created.
    pub fn create(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file = File::create(path)
            .map_err(|e| RecordError::Io { path: path.to_path_buf(), message: e.to_string() })?;
        let mut rec = Self::new(BufWriter::new(file))?;
        rec.path = path.to_path_buf();
        Ok(rec)
    }
}

impl<W: Write + Seek> McapRecorder<W> {
    /// Starts a recording on any seekable writer (a file, a `Cursor<Vec<u8>>`).
    ///
    /// # Errors
    /// [`RecordError::Io`] if the MCAP header cannot be written.
    pub fn new(writer: W) -> Result<Self> {
        let path = PathBuf::from("<writer>");
        let options = mcap::WriteOptions::new().compression(None).library(LIBRARY);
        let writer = options.create(writer).map_err(|e| mcap_error(&path, e))?;
        Ok(Self { writer, path, schemas: HashMap::new(), channels: HashMap::new(), messages: 0 })
    }

    /// Number of messages written so far.
    pub fn message_count(&self) -> u64 {
        self.messages
    }

    /// Writes a `foxglove.FrameTransforms` message on [`TF_TOPIC`] at time `t` (seconds).
    ///
    /// # Errors
    /// An invalid time, a non-finite pose, an empty frame name, or a write failure.
    pub fn frame_transforms(&mut self, t: f64, transforms: &[FrameTransform]) -> Result<()> {
        if let Some(tr) = transforms.iter().find(|tr| tr.parent.is_empty() || tr.child.is_empty()) {
            return Err(invalid(
                TF_TOPIC,
                format!("empty frame name in transform {:?} -> {:?}", tr.parent, tr.child),
            ));
        }
        let ns = time_ns(TF_TOPIC, t)?;
        let mut enc = Enc::default();
        let msg = enc.frame_transforms(ns, transforms);
        self.write(TF_TOPIC, schema::FRAME_TRANSFORMS, ns, enc, &msg)
    }

    /// Writes a `foxglove.SceneUpdate` adding or replacing `entities` on `topic` at time `t`.
    ///
    /// # Errors
    /// An invalid time or lifetime, a non-finite coordinate, an empty entity id or
    /// frame, per-vertex colours of the wrong length, a triangle list whose
    /// length is not a multiple of three, a topic already used for another
    /// schema, or a write failure.
    pub fn scene_update(&mut self, t: f64, topic: &str, entities: &[SceneEntity]) -> Result<()> {
        check_topic(topic)?;
        for e in entities {
            check_entity(topic, e)?;
        }
        let ns = time_ns(topic, t)?;
        let mut enc = Enc::default();
        let msg = enc.scene_update(ns, entities);
        self.write(topic, schema::SCENE_UPDATE, ns, enc, &msg)
    }

    /// Writes a `foxglove.SceneUpdate` deleting every entity on `topic` at time `t`.
    ///
    /// # Errors
    /// As [`scene_update`](Self::scene_update).
    pub fn scene_clear(&mut self, t: f64, topic: &str) -> Result<()> {
        check_topic(topic)?;
        let ns = time_ns(topic, t)?;
        let msg = Enc::scene_clear(ns);
        self.write(topic, schema::SCENE_UPDATE, ns, Enc::default(), &msg)
    }

    /// Writes a `foxglove.PointCloud` of `points` in frame `frame_id` on `topic` at time `t`:
    /// packed little-endian float32 `x, y, z`, plus uint8 `red, green, blue, alpha`
    /// when `colors` is given (one per point).
    ///
    /// # Errors
    /// An invalid time, a non-finite point, a colour count different from the
    /// point count, an empty frame id, a topic used for another schema, or a
    /// write failure.
    pub fn point_cloud(
        &mut self,
        t: f64,
        topic: &str,
        frame_id: &str,
        points: &[Point3<f64>],
        colors: Option<&[Rgba]>,
    ) -> Result<()> {
        check_topic(topic)?;
        if frame_id.is_empty() {
            return Err(invalid(topic, "empty frame id".into()));
        }
        if let Some(c) = colors
            && c.len() != points.len()
        {
            return Err(invalid(topic, format!("{} colours for {} points", c.len(), points.len())));
        }
        let ns = time_ns(topic, t)?;
        let mut enc = Enc::default();
        let msg = enc.point_cloud(ns, frame_id, points, colors);
        self.write(topic, schema::POINT_CLOUD, ns, enc, &msg)
    }

    /// Writes a `foxglove.Log` text message on [`LOG_TOPIC`] at time `t`; `name` is the source.
    ///
    /// # Errors
    /// An invalid time or a write failure.
    pub fn log(&mut self, t: f64, level: LogLevel, name: &str, message: &str) -> Result<()> {
        let ns = time_ns(LOG_TOPIC, t)?;
        let msg = Enc::log(ns, level, name, message);
        self.write(LOG_TOPIC, schema::LOG, ns, Enc::default(), &msg)
    }

    /// Writes the summary section (statistics, indexes) and returns the writer, flushed.
    ///
    /// # Errors
    /// [`RecordError::Io`] if the summary cannot be written or flushed.
    pub fn finish(mut self) -> Result<W> {
        self.writer.finish().map_err(|e| mcap_error(&self.path, e))?;
        let path = self.path;
        let mut inner = self.writer.into_inner();
        inner.flush().map_err(|e| RecordError::Io { path, message: e.to_string() })?;
        Ok(inner)
    }

    fn write(
        &mut self,
        topic: &str,
        schema_name: &'static str,
        ns: u64,
        enc: Enc,
        msg: &Value,
    ) -> Result<()> {
        if let Some(what) = enc.bad {
            return Err(RecordError::NonFinite { topic: topic.to_string(), what });
        }
        let (channel_id, sequence) = self.channel(topic, schema_name)?;
        let data = serde_json::to_vec(msg).expect("a JSON value always serialises");
        let header = mcap::records::MessageHeader { channel_id, sequence, log_time: ns, publish_time: ns };
        self.writer.write_to_known_channel(&header, &data).map_err(|e| mcap_error(&self.path, e))?;
        self.messages += 1;
        Ok(())
    }

    /// The channel of `topic` (created on first use) and the message's sequence number.
    fn channel(&mut self, topic: &str, schema_name: &'static str) -> Result<(u16, u32)> {
        if let Some(ch) = self.channels.get_mut(topic) {
            if ch.schema != schema_name {
                return Err(RecordError::TopicSchemaMismatch {
                    topic: topic.to_string(),
                    existing: ch.schema,
                    requested: schema_name,
                });
            }
            ch.sequence = ch.sequence.wrapping_add(1);
            return Ok((ch.id, ch.sequence));
        }
        let schema_id = match self.schemas.get(schema_name) {
            Some(&id) => id,
            None => {
                let text = schema::schema_text(schema_name).expect("recorder schemas are known");
                let id = self
                    .writer
                    .add_schema(schema_name, schema::SCHEMA_ENCODING, text.as_bytes())
                    .map_err(|e| mcap_error(&self.path, e))?;
                self.schemas.insert(schema_name, id);
                id
            }
        };
        let id = self
            .writer
            .add_channel(schema_id, topic, schema::MESSAGE_ENCODING, &BTreeMap::new())
            .map_err(|e| mcap_error(&self.path, e))?;
        self.channels.insert(topic.to_string(), Channel { id, schema: schema_name, sequence: 1 });
        Ok((id, 1))
    }
}

fn mcap_error(path: &Path, e: mcap::McapError) -> RecordError {
    match e {
        mcap::McapError::Io(io) => RecordError::Io { path: path.to_path_buf(), message: io.to_string() },
        other => RecordError::Mcap(other.to_string()),
    }
}

fn invalid(topic: &str, message: String) -> RecordError {
    RecordError::InvalidInput { topic: topic.to_string(), message }
}

fn time_ns(topic: &str, t: f64) -> Result<u64> {
    seconds_to_ns(t).ok_or_else(|| RecordError::InvalidTime { topic: topic.to_string(), t })
}

fn check_topic(topic: &str) -> Result<()> {
    if topic.is_empty() {
        return Err(invalid(topic, "empty topic name".into()));
    }
    Ok(())
}

fn check_entity(topic: &str, e: &SceneEntity) -> Result<()> {
    if e.id.is_empty() || e.frame_id.is_empty() {
        return Err(invalid(
            topic,
            format!("entity {:?} in frame {:?}: id and frame must be non-empty", e.id, e.frame_id),
        ));
    }
    if let Some(l) = e.lifetime
        && !(l.is_finite() && l >= 0.0)
    {
        return Err(invalid(topic, format!("entity {:?}: lifetime {l} s is not >= 0", e.id)));
    }
    for l in &e.lines {
        if let Some(c) = &l.colors
            && c.len() != l.points.len()
        {
            return Err(invalid(
                topic,
                format!("entity {:?}: line with {} points has {} colours", e.id, l.points.len(), c.len()),
            ));
        }
    }
    for t in &e.triangles {
        if !t.points.len().is_multiple_of(3) {
            return Err(invalid(
                topic,
                format!("entity {:?}: {} triangle vertices is not a multiple of 3", e.id, t.points.len()),
            ));
        }
        if let Some(c) = &t.colors
            && c.len() != t.points.len()
        {
            return Err(invalid(
                topic,
                format!(
                    "entity {:?}: triangle list with {} vertices has {} colours",
                    e.id,
                    t.points.len(),
                    c.len()
                ),
            ));
        }
    }
    Ok(())
}
