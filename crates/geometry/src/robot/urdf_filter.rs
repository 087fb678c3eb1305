//! URDF as shipped: the XML pre-filter run before `urdf-rs` parses a document.
//!
//! Vendor URDFs carry elements no URDF parser needs: `<gazebo>` and
//! `<transmission>` blocks, namespaced extensions such as `drake:` (Drake's
//! `<drake:joint_damping>`, `<drake:proximity_properties>`) and tool-specific
//! attributes. The filter keeps exactly the elements of the URDF specification
//! (`robot/link/visual/...`, `robot/joint/limit/...`) and drops every other
//! element with its subtree, and every prefixed attribute (`drake:foo="..."`),
//! counting what it dropped so the loader can report it as a warning. It never
//! changes a kept element, so extensions cannot change the model.
//!
//! Xacro sources are refused (with the command that expands them) before any
//! parsing: their macros and `${...}` expressions are not URDF.

use std::collections::BTreeMap;

use quick_xml::events::Event;

/// URDF elements allowed inside each URDF element (ROS URDF specification,
/// plus `capsule`, which `urdf-rs` reads).
fn allowed(parent: &str, child: &str) -> bool {
    let list: &[&str] = match parent {
        "" => &["robot"],
        "robot" => &["link", "joint", "material"],
        "link" => &["inertial", "visual", "collision"],
        "inertial" => &["origin", "mass", "inertia"],
        "visual" => &["origin", "geometry", "material"],
        "collision" => &["origin", "geometry"],
        "geometry" => &["box", "cylinder", "sphere", "capsule", "mesh"],
        "material" => &["color", "texture"],
        "joint" => &[
            "origin",
            "parent",
            "child",
            "axis",
            "calibration",
            "dynamics",
            "limit",
            "mimic",
            "safety_controller",
        ],
        _ => &[],
    };
    list.contains(&child)
}

/// What the filter dropped: element and attribute names with their counts.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub(crate) struct Skipped {
    /// `<name>` (or `<prefix:name>`) -> how many were dropped with their subtrees.
    pub(crate) elements: BTreeMap<String, usize>,
    /// Prefixed attribute names -> count.
    pub(crate) attributes: BTreeMap<String, usize>,
}

impl Skipped {
    /// One line listing what was skipped, or `None` when nothing was.
    pub(crate) fn warning(&self) -> Option<String> {
        if self.elements.is_empty() && self.attributes.is_empty() {
            return None;
        }
        let list = |m: &BTreeMap<String, usize>, f: &dyn Fn(&str) -> String| {
            m.iter()
                .map(|(k, n)| if *n == 1 { f(k) } else { format!("{} x{n}", f(k)) })
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut parts = Vec::new();
        if !self.elements.is_empty() {
            parts.push(format!("elements {}", list(&self.elements, &|k| format!("<{k}>"))));
        }
        if !self.attributes.is_empty() {
            parts.push(format!("attributes {}", list(&self.attributes, &|k| k.to_string())));
        }
        Some(format!("ignored URDF extensions (no effect on the model): {}", parts.join("; ")))
    }
}

/// Whether `text` (read from `file`) is a xacro source rather than URDF: a
/// `.xacro` file name or `<xacro:...>` elements. (Expanded URDFs often keep
/// the `xmlns:xacro` declaration; that alone is not a xacro source.)
pub(crate) fn is_xacro(file: &str, text: &str) -> bool {
    file.to_ascii_lowercase().ends_with(".xacro") || text.contains("<xacro:")
}

/// The one-line refusal of a xacro source.
pub(crate) fn xacro_hint(file: &str) -> String {
    let stem = file.strip_suffix(".xacro").unwrap_or(file);
    let out = if stem.ends_with(".urdf") { stem.to_string() } else { format!("{stem}.urdf") };
    format!("this is a xacro source, not URDF; expand it first: xacro {file} > {out}")
}

/// Removes non-URDF elements (with their subtrees) and prefixed attributes.
/// Returns the filtered document and what was dropped; malformed XML is
/// returned as an error message with its byte offset.
pub(crate) fn filter(text: &str) -> Result<(String, Skipped), String> {
    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut out = String::with_capacity(text.len());
    let mut skipped = Skipped::default();
    // Names of the open kept elements.
    let mut stack: Vec<String> = Vec::new();
    // Depth inside a dropped subtree (0 = not dropping).
    let mut drop_depth = 0usize;
    loop {
        let start = reader.buffer_position() as usize;
        let event =
            reader.read_event().map_err(|e| format!("{e} (near byte {})", reader.error_position()))?;
        let end = reader.buffer_position() as usize;
        let raw = &text[start..end];
        match event {
            Event::Eof => break,
            Event::Start(ref e) | Event::Empty(ref e) => {
                let empty = matches!(event, Event::Empty(_));
                if drop_depth > 0 {
                    if !empty {
                        drop_depth += 1;
                    }
                    continue;
                }
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                let parent = stack.last().map_or("", String::as_str);
                if name.contains(':') || !allowed(parent, &name) {
                    *skipped.elements.entry(name).or_default() += 1;
                    if !empty {
                        drop_depth = 1;
                    }
                    continue;
                }
                let mut prefixed = Vec::new();
                for a in e.attributes().with_checks(false) {
                    let a = a.map_err(|err| format!("{err} in <{name}>"))?;
                    let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
                    if key.contains(':') {
                        prefixed.push(key);
                    }
                }
                if prefixed.is_empty() {
                    out.push_str(raw);
                } else {
                    out.push('<');
                    out.push_str(&name);
                    for a in e.attributes().with_checks(false).flatten() {
                        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
                        if key.contains(':') {
                            continue;
                        }
                        out.push_str(&format!(" {key}=\"{}\"", String::from_utf8_lossy(&a.value)));
                    }
                    out.push_str(if empty { "/>" } else { ">" });
                    for k in prefixed.into_iter().filter(|k| !k.starts_with("xmlns:")) {
                        *skipped.attributes.entry(k).or_default() += 1;
                    }
                }
                if !empty {
                    stack.push(name);
                }
            }
            Event::End(_) => {
                if drop_depth > 0 {
                    drop_depth -= 1;
                    continue;
                }
                stack.pop();
                out.push_str(raw);
            }
            _ => {
                if drop_depth == 0 {
                    out.push_str(raw);
                }
            }
        }
    }
    Ok((out, skipped))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drops_extensions_and_keeps_urdf() {
        let text = r#"<?xml version="1.0"?>
<robot name="r" xmlns:drake="http://drake.mit.edu">
  <link name="a" drake:tag="x"><visual><geometry><box size="1 1 1"/></geometry></visual>
    <collision><drake:proximity_properties><drake:mu value="1"/></drake:proximity_properties>
      <geometry><box size="1 1 1"/></geometry></collision></link>
  <gazebo reference="a"><material>Gazebo/Grey</material></gazebo>
  <transmission name="t"><joint name="j"/></transmission>
  <link name="b"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/><drake:joint_damping/></joint>
</robot>"#;
        let (out, skipped) = filter(text).unwrap();
        assert!(!out.contains("drake") && !out.contains("gazebo") && !out.contains("transmission"), "{out}");
        assert!(out.contains(r#"<box size="1 1 1"/>"#) && out.contains(r#"<parent link="a"/>"#));
        assert_eq!(skipped.elements["drake:proximity_properties"], 1);
        assert_eq!(skipped.elements["gazebo"], 1);
        assert_eq!(skipped.elements["drake:joint_damping"], 1);
        assert!(!skipped.elements.contains_key("drake:mu")); // inside a dropped subtree
        assert_eq!(skipped.attributes["drake:tag"], 1);
        let w = skipped.warning().unwrap();
        assert!(w.contains("<gazebo>") && w.contains("drake:tag"), "{w}");
        let (same, none) = filter(&out).unwrap();
        assert_eq!(same, out);
        assert!(none.warning().is_none());
    }

    #[test]
    fn xacro_is_recognised_with_a_hint() {
        assert!(is_xacro("g.urdf.xacro", "<robot/>"));
        assert!(is_xacro("g.urdf", r#"<robot><xacro:macro name="m"/></robot>"#));
        assert!(!is_xacro("g.urdf", r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"/>"#));
        assert_eq!(
            xacro_hint("g.urdf.xacro"),
            "this is a xacro source, not URDF; expand it first: xacro g.urdf.xacro > g.urdf"
        );
    }

    #[test]
    fn malformed_xml_is_an_error() {
        assert!(filter("<robot><link name='a'></robot>").is_err());
    }
}
