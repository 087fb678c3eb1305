//! Foxglove's JSON Schemas for the message types the recorder writes.
//!
//! Foxglove Studio recognises a channel by its schema *name*
//! (`foxglove.SceneUpdate`, ...) with schema encoding `jsonschema` and message
//! encoding `json`; the schema text is embedded in the file so other tools can
//! validate the messages. The schemas are assembled here from the shared
//! building blocks of Foxglove's message definitions (time, duration, Vector3,
//! Point3, Quaternion, Pose, Color) and list the fields this recorder emits with
//! Foxglove's field names and JSON types.

use serde_json::{Map, Value, json};

/// Schema name of a list of frame transforms.
pub const FRAME_TRANSFORMS: &str = "foxglove.FrameTransforms";
/// Schema name of a 3D scene update.
pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";
/// Schema name of a packed point cloud.
pub const POINT_CLOUD: &str = "foxglove.PointCloud";
/// Schema name of a text log message.
pub const LOG: &str = "foxglove.Log";

/// Schema encoding of every schema (MCAP well-known encoding).
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// Message encoding of every channel (MCAP well-known encoding).
pub const MESSAGE_ENCODING: &str = "json";

/// The JSON Schema text of the schema called `name`, or `None` for an unknown name.
pub fn schema_text(name: &str) -> Option<String> {
    let value = match name {
        FRAME_TRANSFORMS => frame_transforms(),
        SCENE_UPDATE => scene_update(),
        POINT_CLOUD => point_cloud(),
        LOG => log(),
        _ => return None,
    };
    Some(serde_json::to_string_pretty(&value).expect("a JSON value always serialises"))
}

fn object(title: Option<&str>, description: &str, properties: Value) -> Value {
    let mut m = Map::new();
    if let Some(t) = title {
        m.insert("title".into(), json!(t));
    }
    m.insert("description".into(), json!(description));
    m.insert("type".into(), json!("object"));
    m.insert("properties".into(), properties);
    Value::Object(m)
}

fn top(title: &str, description: &str, properties: Value) -> Value {
    let mut v = object(Some(title), description, properties);
    v.as_object_mut()
        .expect("object")
        .insert("$comment".into(), json!("Written by dexplan-sim after Foxglove's message schemas"));
    v
}

fn array(items: Value, description: &str) -> Value {
    json!({ "type": "array", "items": items, "description": description })
}

fn number(description: &str) -> Value {
    json!({ "type": "number", "description": description })
}

fn string(description: &str) -> Value {
    json!({ "type": "string", "description": description })
}

fn time(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "time",
        "properties": {
            "sec": { "type": "integer", "minimum": 0 },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "description": description
    })
}

fn duration(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "duration",
        "properties": {
            "sec": { "type": "integer" },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "description": description
    })
}

fn vector3(description: &str) -> Value {
    object(
        Some("foxglove.Vector3"),
        description,
        json!({
            "x": number("x coordinate length"),
            "y": number("y coordinate length"),
            "z": number("z coordinate length")
        }),
    )
}

fn point3() -> Value {
    object(
        Some("foxglove.Point3"),
        "A point representing a position in 3D space",
        json!({
            "x": number("x coordinate position"),
            "y": number("y coordinate position"),
            "z": number("z coordinate position")
        }),
    )
}

fn quaternion(description: &str) -> Value {
    object(
        Some("foxglove.Quaternion"),
        description,
        json!({
            "x": number("x value"),
            "y": number("y value"),
            "z": number("z value"),
            "w": number("w value")
        }),
    )
}

fn pose(description: &str) -> Value {
    object(
        Some("foxglove.Pose"),
        description,
        json!({
            "position": vector3("Point denoting position in 3D space"),
            "orientation": quaternion("Quaternion denoting orientation in 3D space")
        }),
    )
}

fn color(description: &str) -> Value {
    object(
        Some("foxglove.Color"),
        description,
        json!({
            "r": number("Red value between 0 and 1"),
            "g": number("Green value between 0 and 1"),
            "b": number("Blue value between 0 and 1"),
            "a": number("Alpha value between 0 and 1")
        }),
    )
}

fn enumeration(title: &str, description: &str, cases: &[&str]) -> Value {
    let one_of: Vec<Value> =
        cases.iter().enumerate().map(|(i, c)| json!({ "title": c, "const": i })).collect();
    json!({ "title": title, "description": description, "oneOf": one_of })
}

fn frame_transform() -> Value {
    object(
        Some("foxglove.FrameTransform"),
        "A transform between two reference frames in 3D space",
        json!({
            "timestamp": time("Timestamp of transform"),
            "parent_frame_id": string("Name of the parent frame"),
            "child_frame_id": string("Name of the child frame"),
            "translation": vector3("Translation component of the transform"),
            "rotation": quaternion("Rotation component of the transform")
        }),
    )
}

fn frame_transforms() -> Value {
    top(
        FRAME_TRANSFORMS,
        "An array of FrameTransform messages",
        json!({ "transforms": array(frame_transform(), "Array of transforms") }),
    )
}

fn sized_primitive(title: &str, description: &str, what: &str) -> Value {
    object(
        Some(title),
        description,
        json!({
            "pose": pose(&format!("Position of the center of the {what} and orientation of the {what}")),
            "size": vector3(&format!("Size of the {what} along each axis")),
            "color": color(&format!("Color of the {what}"))
        }),
    )
}

fn arrow() -> Value {
    object(
        Some("foxglove.ArrowPrimitive"),
        "A primitive representing an arrow",
        json!({
            "pose": pose("Position of the arrow's tail and orientation of the arrow. Identity orientation means the arrow points in the +x direction."),
            "shaft_length": number("Length of the arrow shaft"),
            "shaft_diameter": number("Diameter of the arrow shaft"),
            "head_length": number("Length of the arrow head"),
            "head_diameter": number("Diameter of the arrow head"),
            "color": color("Color of the arrow")
        }),
    )
}

fn indices() -> Value {
    array(
        json!({ "type": "integer", "minimum": 0 }),
        "Indices into the `points` and `colors` attribute arrays",
    )
}

fn line() -> Value {
    object(
        Some("foxglove.LinePrimitive"),
        "A primitive representing a series of points connected by lines",
        json!({
            "type": enumeration("foxglove.LineType", "Drawing primitive to use for lines",
                &["LINE_STRIP", "LINE_LOOP", "LINE_LIST"]),
            "pose": pose("Origin of lines relative to reference frame"),
            "thickness": number("Line thickness"),
            "scale_invariant": { "type": "boolean", "description": "Whether `thickness` is in screen pixels (true) or world units (false)" },
            "points": array(point3(), "Points along the line"),
            "color": color("Solid color to use for the whole line. One of `color` or `colors` must be provided."),
            "colors": array(color("A color in RGBA format"), "Per-point colors (same length as `points`)"),
            "indices": indices()
        }),
    )
}

fn triangles() -> Value {
    object(
        Some("foxglove.TriangleListPrimitive"),
        "A primitive representing a set of triangles or a surface tiled by triangles",
        json!({
            "pose": pose("Origin of triangles relative to reference frame"),
            "points": array(point3(), "Vertices to use for triangles, interpreted as a list of triples (0-1-2, 3-4-5, ...)"),
            "color": color("Solid color to use for the whole shape. One of `color` or `colors` must be provided."),
            "colors": array(color("A color in RGBA format"), "Per-vertex colors (same length as `points`)"),
            "indices": indices()
        }),
    )
}

fn text() -> Value {
    object(
        Some("foxglove.TextPrimitive"),
        "A primitive representing a text label",
        json!({
            "pose": pose("Position of the center of the text box and orientation of the text"),
            "billboard": { "type": "boolean", "description": "Whether the text should respect `pose.orientation` (false) or always face the camera (true)" },
            "font_size": number("Font size (height of one line of text)"),
            "scale_invariant": { "type": "boolean", "description": "Whether `font_size` is in screen pixels (true) or world units (false)" },
            "color": color("Color of the text"),
            "text": string("Text")
        }),
    )
}

fn scene_entity() -> Value {
    object(
        Some("foxglove.SceneEntity"),
        "A visual element in a 3D scene. An entity may be composed of multiple primitives which all share the same frame of reference.",
        json!({
            "timestamp": time("Timestamp of the entity"),
            "frame_id": string("Frame of reference"),
            "id": string("Identifier for the entity. A entity will replace any prior entity on the same topic with the same `id`."),
            "lifetime": duration("Length of time (relative to `timestamp`) after which the entity should be automatically removed. Zero value indicates the entity should remain visible until it is replaced or deleted."),
            "frame_locked": { "type": "boolean", "description": "Whether the entity should keep its location in the fixed frame (false) or follow the frame specified in `frame_id` as it moves relative to the fixed frame (true)" },
            "metadata": array(object(Some("foxglove.KeyValuePair"), "A key with its associated value",
                json!({ "key": string("Key"), "value": string("Value") })),
                "Additional user-provided metadata associated with the entity. Keys must be unique."),
            "arrows": array(arrow(), "Arrow primitives"),
            "cubes": array(sized_primitive("foxglove.CubePrimitive", "A primitive representing a cube or rectangular prism", "cube"), "Cube primitives"),
            "spheres": array(sized_primitive("foxglove.SpherePrimitive", "A primitive representing a sphere or ellipsoid", "sphere"), "Sphere primitives"),
            "cylinders": array(json!({ "title": "foxglove.CylinderPrimitive", "type": "object", "description": "A primitive representing a cylinder, elliptic cylinder, or truncated cone (not written by this recorder)" }), "Cylinder primitives"),
            "lines": array(line(), "Line primitives"),
            "triangles": array(triangles(), "Triangle list primitives"),
            "texts": array(text(), "Text primitives"),
            "models": array(json!({ "title": "foxglove.ModelPrimitive", "type": "object", "description": "A primitive representing a 3D model file (not written by this recorder)" }), "Model primitives")
        }),
    )
}

fn scene_update() -> Value {
    let deletion = object(
        Some("foxglove.SceneEntityDeletion"),
        "Command to remove previously published entities",
        json!({
            "timestamp": time("Timestamp of the deletion. Only matching entities earlier than this timestamp will be deleted."),
            "type": enumeration("foxglove.SceneEntityDeletionType", "Type of deletion action to perform", &["MATCHING_ID", "ALL"]),
            "id": string("Identifier which must match if `type` is `MATCHING_ID`.")
        }),
    );
    top(
        SCENE_UPDATE,
        "An update to the entities displayed in a 3D scene",
        json!({
            "deletions": array(deletion, "Scene entities to delete"),
            "entities": array(scene_entity(), "Scene entities to add or replace")
        }),
    )
}

fn point_cloud() -> Value {
    let field = object(
        Some("foxglove.PackedElementField"),
        "A field present within each element in a byte array of packed elements.",
        json!({
            "name": string("Name of the field"),
            "offset": { "type": "integer", "minimum": 0, "description": "Byte offset from start of data buffer" },
            "type": enumeration("foxglove.NumericType", "Type of data in the field. Integers are stored using little-endian byte order.",
                &["UNKNOWN", "UINT8", "INT8", "UINT16", "INT16", "UINT32", "INT32", "FLOAT32", "FLOAT64"])
        }),
    );
    top(
        POINT_CLOUD,
        "A collection of N-dimensional points, which may contain additional fields with information like normals, intensity, etc.",
        json!({
            "timestamp": time("Timestamp of point cloud"),
            "frame_id": string("Frame of reference"),
            "pose": pose("The origin of the point cloud relative to the frame of reference"),
            "point_stride": { "type": "integer", "minimum": 0, "description": "Number of bytes between points in the `data`" },
            "fields": array(field, "Fields in `data`. At least 2 coordinate fields from `x`, `y`, and `z` are required for each point's position; `red`, `green`, `blue`, and `alpha` are optional for customizing each point's color."),
            "data": { "type": "string", "contentEncoding": "base64", "description": "Point data, interpreted using `fields`" }
        }),
    )
}

fn log() -> Value {
    top(
        LOG,
        "A log message",
        json!({
            "timestamp": time("Timestamp of log message"),
            "level": enumeration("foxglove.LogLevel", "Log level",
                &["UNKNOWN", "DEBUG", "INFO", "WARNING", "ERROR", "FATAL"]),
            "message": string("Log message"),
            "name": string("Process or node name"),
            "file": string("Filename"),
            "line": { "type": "integer", "minimum": 0, "description": "Line number in the file" }
        }),
    )
}
