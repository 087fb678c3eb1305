//! Round-trip tests: write recordings, read them back with the mcap crate's
//! reader, and validate every JSON message against the JSON Schema embedded
//! for its channel (strictly: every schema property present, no extra keys,
//! types, enum constants and integer ranges respected).

use std::collections::BTreeMap;
use std::io::Cursor;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde_json::Value;

use super::*;

/// Checks `value` against `schema`, returning the path of the first violation.
fn validate(value: &Value, schema: &Value, path: &str) -> std::result::Result<(), String> {
    if let Some(cases) = schema.get("oneOf").and_then(Value::as_array) {
        let ok = cases.iter().any(|c| c.get("const") == Some(value));
        return if ok { Ok(()) } else { Err(format!("{path}: {value} not in enum")) };
    }
    let ty = schema.get("type").and_then(Value::as_str);
    let type_ok = match ty {
        Some("object") => value.is_object(),
        Some("array") => value.is_array(),
        Some("string") => value.is_string(),
        Some("number") => value.is_number(),
        Some("integer") => value.is_u64() || value.is_i64(),
        Some("boolean") => value.is_boolean(),
        None => true,
        Some(other) => return Err(format!("{path}: unknown schema type {other}")),
    };
    if !type_ok {
        return Err(format!("{path}: {value} is not of type {ty:?}"));
    }
    if let Some(min) = schema.get("minimum").and_then(Value::as_f64)
        && value.as_f64().is_some_and(|v| v < min)
    {
        return Err(format!("{path}: {value} < minimum {min}"));
    }
    if let Some(max) = schema.get("maximum").and_then(Value::as_f64)
        && value.as_f64().is_some_and(|v| v > max)
    {
        return Err(format!("{path}: {value} > maximum {max}"));
    }
    if schema.get("contentEncoding").and_then(Value::as_str) == Some("base64") {
        decode_base64(value.as_str().unwrap_or("#")).ok_or(format!("{path}: not base64"))?;
    }
    if let (Some(props), Some(obj)) = (schema.get("properties").and_then(Value::as_object), value.as_object())
    {
        for (key, sub) in props {
            let v = obj.get(key).ok_or(format!("{path}: missing key {key}"))?;
            validate(v, sub, &format!("{path}.{key}"))?;
        }
        if let Some(extra) = obj.keys().find(|k| !props.contains_key(*k)) {
            return Err(format!("{path}: key {extra} not in schema"));
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), value.as_array()) {
        for (i, v) in arr.iter().enumerate() {
            validate(v, items, &format!("{path}[{i}]"))?;
        }
    }
    Ok(())
}

fn decode_base64(s: &str) -> Option<Vec<u8>> {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    if !s.len().is_multiple_of(4) {
        return None;
    }
    let mut out = Vec::new();
    for chunk in s.as_bytes().chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let mut n = 0u32;
        for &c in chunk {
            let v = if c == b'=' { 0 } else { A.iter().position(|&a| a == c)? as u32 };
            n = (n << 6) | v;
        }
        let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&bytes[..3 - pad]);
    }
    Some(out)
}

struct ReadBack {
    /// (topic, schema name, schema encoding, message encoding) per channel.
    channels: BTreeMap<String, (String, String, String)>,
    /// (topic, log time ns, sequence, decoded JSON) in file order.
    messages: Vec<(String, u64, u32, Value)>,
    summary: mcap::Summary,
}

fn read_back(bytes: &[u8]) -> ReadBack {
    let summary = mcap::Summary::read(bytes).unwrap().expect("summary written");
    let mut channels = BTreeMap::new();
    let mut messages = Vec::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(m.log_time, m.publish_time);
        let json: Value = serde_json::from_slice(&m.data).unwrap();
        let schema_json: Value = serde_json::from_slice(&schema.data).unwrap();
        assert_eq!(schema_json["title"], Value::from(schema.name.as_str()));
        if let Err(e) = validate(&json, &schema_json, &m.channel.topic) {
            panic!("{}: {e}", schema.name);
        }
        channels.insert(
            m.channel.topic.clone(),
            (schema.name.clone(), schema.encoding.clone(), m.channel.message_encoding.clone()),
        );
        messages.push((m.channel.topic.clone(), m.log_time, m.sequence, json));
    }
    ReadBack { channels, messages, summary }
}

fn palm_pose(k: usize) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.01 * k as f64, -0.02, 0.3),
        UnitQuaternion::from_euler_angles(0.1, 0.2 * k as f64, -0.3),
    )
}

fn full_entity() -> SceneEntity {
    let verts = [Point3::origin(), Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.1, 0.0)];
    SceneEntity::new("hand", "palm")
        .with_lifetime(0.25)
        .with_metadata("error", "0.001")
        .with_cube(Cube {
            pose: Isometry3::translation(0.0, 0.0, 0.05),
            size: Vector3::new(0.04, 0.02, 0.01),
            color: Rgba::GREY,
        })
        .with_sphere(Sphere::at(Point3::new(0.0, 0.01, 0.0), 0.005, Rgba::RED))
        .with_arrow(Arrow::between(Point3::origin(), Point3::new(0.0, 0.0, 0.1), 0.002, Rgba::BLUE))
        .with_line(Line::segments(&[(verts[0], verts[1]), (verts[1], verts[2])], 2.0, Rgba::GREEN))
        .with_triangles(Triangles::from_mesh(&verts, &[[0, 1, 2]], Rgba::WHITE))
        .with_text(Text {
            position: Point3::new(0.0, 0.0, 0.12),
            font_size: 12.0,
            color: Rgba::WHITE,
            text: "grasp 1".into(),
        })
}

#[test]
fn recording_reads_back_with_schemas_channels_counts_and_times() {
    let cloud: Vec<Point3<f64>> =
        (0..50).map(|i| Point3::new(0.001 * i as f64, -0.5 + 0.01 * i as f64, 0.25)).collect();
    let colors: Vec<Rgba> = (0..50).map(|i| Rgba::rgb(i as f64 / 49.0, 0.5, 0.0)).collect();

    let mut rec = McapRecorder::new(Cursor::new(Vec::new())).unwrap();
    rec.point_cloud(0.0, "/object", "world", &cloud, None).unwrap();
    for k in 0..5 {
        let t = 0.1 * k as f64;
        rec.frame_transforms(t, &[FrameTransform::new("world", "palm", palm_pose(k))]).unwrap();
        rec.scene_update(t, "/hand", &[full_entity()]).unwrap();
        rec.point_cloud(t, "/hand_points", "palm", &cloud[..10], Some(&colors[..10])).unwrap();
    }
    rec.scene_clear(0.5, "/hand").unwrap();
    rec.log(1.25, LogLevel::Info, "isf", "done").unwrap();
    assert_eq!(rec.message_count(), 1 + 15 + 2);
    let bytes = rec.finish().unwrap().into_inner();

    let rb = read_back(&bytes);
    let expect = |schema: &str| (schema.to_string(), "jsonschema".to_string(), "json".to_string());
    let want: BTreeMap<String, _> = [
        ("/object", expect("foxglove.PointCloud")),
        ("/tf", expect("foxglove.FrameTransforms")),
        ("/hand", expect("foxglove.SceneUpdate")),
        ("/hand_points", expect("foxglove.PointCloud")),
        ("/log", expect("foxglove.Log")),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    assert_eq!(rb.channels, want);

    // Counts per topic, from the stream and from the summary statistics.
    let count = |topic: &str| rb.messages.iter().filter(|m| m.0 == topic).count();
    assert_eq!(
        (count("/object"), count("/tf"), count("/hand"), count("/hand_points"), count("/log")),
        (1, 5, 6, 5, 1)
    );
    let stats = rb.summary.stats.as_ref().unwrap();
    assert_eq!(stats.message_count, 18);
    assert_eq!(stats.schema_count, 4);
    assert_eq!(stats.channel_count, 5);
    assert_eq!(stats.message_start_time, 0);
    assert_eq!(stats.message_end_time, 1_250_000_000);

    // Per-topic sequences count up from 1; log times match the JSON timestamps.
    let tf: Vec<_> = rb.messages.iter().filter(|m| m.0 == "/tf").collect();
    for (k, (_, ns, seq, json)) in tf.iter().enumerate() {
        assert_eq!(*seq, k as u32 + 1);
        assert_eq!(*ns, 100_000_000 * k as u64);
        let tr = &json["transforms"][0];
        assert_eq!(tr["timestamp"]["sec"], 0);
        assert_eq!(tr["timestamp"]["nsec"].as_u64().unwrap(), *ns);
        assert_eq!(tr["parent_frame_id"], "world");
        assert_eq!(tr["child_frame_id"], "palm");
        let p = palm_pose(k);
        let q = p.rotation.as_ref();
        assert!((tr["translation"]["x"].as_f64().unwrap() - p.translation.x).abs() < 1e-15);
        assert!((tr["rotation"]["w"].as_f64().unwrap() - q.w).abs() < 1e-15);
        assert!((tr["rotation"]["y"].as_f64().unwrap() - q.j).abs() < 1e-15);
    }
    let log = rb.messages.iter().find(|m| m.0 == "/log").unwrap();
    assert_eq!(log.3["timestamp"], serde_json::json!({ "sec": 1, "nsec": 250_000_000 }));
    assert_eq!(log.3["level"], 2);

    // The entity carries every primitive and its lifetime.
    let hand = &rb.messages.iter().find(|m| m.0 == "/hand").unwrap().3["entities"][0];
    assert_eq!(hand["lifetime"], serde_json::json!({ "sec": 0, "nsec": 250_000_000 }));
    for key in ["cubes", "spheres", "arrows", "lines", "triangles", "texts"] {
        assert_eq!(hand[key].as_array().unwrap().len(), 1, "{key}");
    }
    assert_eq!(hand["lines"][0]["points"].as_array().unwrap().len(), 4);
    assert_eq!(hand["triangles"][0]["points"].as_array().unwrap().len(), 3);
    let clear = &rb.messages.iter().rfind(|m| m.0 == "/hand").unwrap().3;
    assert_eq!(clear["deletions"][0]["type"], 1);
}

#[test]
fn point_cloud_bytes_decode_to_the_points_and_colours() {
    let pts = [Point3::new(0.5, -1.25, 2.0), Point3::new(1e-3, 0.0, -7.5)];
    let cols = [Rgba::rgb(1.0, 0.0, 0.5), Rgba::new(0.0, 1.0, 0.0, 0.2)];
    let mut rec = McapRecorder::new(Cursor::new(Vec::new())).unwrap();
    rec.point_cloud(2.0, "/c", "world", &pts, Some(&cols)).unwrap();
    rec.point_cloud(3.0, "/plain", "world", &pts, None).unwrap();
    let rb = read_back(&rec.finish().unwrap().into_inner());

    let msg = &rb.messages[0].3;
    assert_eq!(msg["point_stride"], 16);
    let names: Vec<&str> =
        msg["fields"].as_array().unwrap().iter().map(|f| f["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["x", "y", "z", "red", "green", "blue", "alpha"]);
    let data = decode_base64(msg["data"].as_str().unwrap()).unwrap();
    assert_eq!(data.len(), 32);
    for (i, p) in pts.iter().enumerate() {
        let rec = &data[16 * i..16 * (i + 1)];
        for k in 0..3 {
            let v = f32::from_le_bytes(rec[4 * k..4 * k + 4].try_into().unwrap());
            assert_eq!(v, p[k] as f32);
        }
        assert_eq!(&rec[12..16], &cols[i].to_bytes());
    }
    let plain = &rb.messages[1].3;
    assert_eq!(plain["point_stride"], 12);
    assert_eq!(plain["fields"].as_array().unwrap().len(), 3);
    assert_eq!(decode_base64(plain["data"].as_str().unwrap()).unwrap().len(), 24);
}

#[test]
fn file_recording_is_created_and_flushed() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut rec = McapRecorder::create(&path).unwrap();
    rec.log(0.0, LogLevel::Warning, "test", "hello").unwrap();
    rec.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let rb = read_back(&bytes);
    assert_eq!(rb.messages.len(), 1);
    assert_eq!(rb.messages[0].3["message"], "hello");
    assert!(bytes.ends_with(b"\x89MCAP0\r\n"));
}

#[test]
fn bad_input_gives_clear_errors_and_writes_nothing() {
    let mut rec = McapRecorder::new(Cursor::new(Vec::new())).unwrap();
    let nan = Point3::new(f64::NAN, 0.0, 0.0);
    let err = rec.point_cloud(0.0, "/c", "world", &[nan], None).unwrap_err();
    assert!(matches!(err, RecordError::NonFinite { what: "points", .. }), "{err}");
    let err = rec.point_cloud(-1.0, "/c", "world", &[], None).unwrap_err();
    assert!(matches!(err, RecordError::InvalidTime { .. }), "{err}");
    let err = rec.point_cloud(0.0, "/c", "world", &[Point3::origin()], Some(&[])).unwrap_err();
    assert!(err.to_string().contains("0 colours for 1 points"), "{err}");
    let mut bad = full_entity();
    bad.spheres[0].size.x = f64::INFINITY;
    let err = rec.scene_update(0.0, "/s", &[bad]).unwrap_err();
    assert!(matches!(err, RecordError::NonFinite { what: "sphere size", .. }), "{err}");
    let mut bad = full_entity();
    bad.triangles[0].points.pop();
    assert!(rec.scene_update(0.0, "/s", &[bad]).unwrap_err().to_string().contains("multiple of 3"));
    let err =
        rec.frame_transforms(0.0, &[FrameTransform::new("", "palm", Isometry3::identity())]).unwrap_err();
    assert!(err.to_string().contains("empty frame name"), "{err}");
    let err = rec.frame_transforms(f64::NAN, &[]).unwrap_err();
    assert!(matches!(err, RecordError::InvalidTime { .. }));
    assert_eq!(rec.message_count(), 0);

    // A topic keeps its schema.
    rec.point_cloud(0.0, "/c", "world", &[Point3::origin()], None).unwrap();
    let err = rec.scene_update(0.0, "/c", &[]).unwrap_err();
    assert!(matches!(err, RecordError::TopicSchemaMismatch { existing: "foxglove.PointCloud", .. }), "{err}");
    let rb = read_back(&rec.finish().unwrap().into_inner());
    assert_eq!(rb.messages.len(), 1);
}

#[test]
fn unwritable_path_names_the_file() {
    let err = McapRecorder::create("/nonexistent-dir/run.mcap").unwrap_err();
    assert!(err.to_string().starts_with("/nonexistent-dir/run.mcap:"), "{err}");
}

#[test]
fn validator_rejects_wrong_messages() {
    // The schema check used above can fail: a missing key, a wrong type, an extra key.
    let schema: Value = serde_json::from_str(schema::schema_text(schema::LOG).unwrap()).unwrap();
    let good = encode::Enc::log(5, LogLevel::Error, "n", "m");
    assert!(validate(&good, &schema, "log").is_ok());
    let mut missing = good.clone();
    missing.as_object_mut().unwrap().remove("name");
    assert!(validate(&missing, &schema, "log").unwrap_err().contains("missing key name"));
    let mut wrong = good.clone();
    wrong["level"] = Value::from(9);
    assert!(validate(&wrong, &schema, "log").unwrap_err().contains("not in enum"));
    let mut extra = good.clone();
    extra["colour"] = Value::from("red");
    assert!(validate(&extra, &schema, "log").unwrap_err().contains("not in schema"));
    let mut nsec = good;
    nsec["timestamp"]["nsec"] = Value::from(1_000_000_000u64);
    assert!(validate(&nsec, &schema, "log").unwrap_err().contains("maximum"));
    assert_eq!(schema::schema_text("foxglove.Unknown"), None);
}
