//! URDF loading: parses with `urdf-rs`, then validates and converts to a
//! [`RobotModel`] (topological link order, resolved mimic couplings, actuated
//! DOFs and their limits). Every error names the file and the element.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::geometry::{MeshSource, convert_geometry};
use super::urdf_filter::{filter, is_xacro, xacro_hint};
use super::{Coupling, Dof, Inertial, Joint, JointKind, Link, LoadOptions, RobotModel};
use crate::error::{GeometryError, Origin, Result};

/// Converts a URDF pose to an isometry (URDF rpy = fixed-axis roll, pitch, yaw).
pub(crate) fn pose_to_isometry(pose: &urdf_rs::Pose) -> Option<Isometry3<f64>> {
    let [x, y, z] = pose.xyz.0;
    let [r, p, w] = pose.rpy.0;
    if ![x, y, z, r, p, w].iter().all(|v| v.is_finite()) {
        return None;
    }
    Some(Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(r, p, w)))
}

impl RobotModel {
    /// Loads a URDF file. Mesh paths are resolved as described in
    /// [`LoadOptions`]; relative mesh paths against the URDF's folder.
    pub fn from_urdf_file(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Self> {
        let path = path.as_ref();
        let text =
            std::fs::read_to_string(path).map_err(|e| GeometryError::io(path.display().to_string(), &e))?;
        let base = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Self::from_urdf_str_with(&text, Some(base), &path.display().to_string(), options)
    }

    /// Loads URDF text with default [`LoadOptions`]. `base_dir` is the folder
    /// relative mesh paths are resolved against (`None`: meshes must be
    /// absolute or `package://` paths found via the options);
    /// `name_for_errors` names the text in error messages.
    ///
    /// ```
    /// use dexplan_geometry::robot::RobotModel;
    /// let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
    ///   <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
    ///   <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    /// let robot = RobotModel::from_urdf_str(urdf, None, "inline").unwrap();
    /// assert_eq!((robot.num_links(), robot.num_dofs()), (2, 1));
    /// let bad = RobotModel::from_urdf_str("<robot name='r'><link name='a'/></robt>", None, "broken.urdf");
    /// assert!(bad.unwrap_err().to_string().contains("broken.urdf"));
    /// ```
    pub fn from_urdf_str(text: &str, base_dir: Option<&Path>, name_for_errors: &str) -> Result<Self> {
        Self::from_urdf_str_with(text, base_dir, name_for_errors, &LoadOptions::default())
    }

    /// [`RobotModel::from_urdf_str`] with explicit [`LoadOptions`].
    pub fn from_urdf_str_with(
        text: &str,
        base_dir: Option<&Path>,
        name_for_errors: &str,
        options: &LoadOptions,
    ) -> Result<Self> {
        Self::load_urdf(text, name_for_errors, MeshSource { base: base_dir, options, embedded: &[] })
    }

    /// The loader behind every URDF entry point.
    pub(crate) fn load_urdf(text: &str, name_for_errors: &str, src: MeshSource<'_>) -> Result<Self> {
        let origin = Origin::file(name_for_errors);
        if is_xacro(name_for_errors, text) {
            return Err(GeometryError::UnsupportedFormat {
                file: name_for_errors.to_string(),
                message: xacro_hint(name_for_errors),
            });
        }
        let (filtered, skipped) = filter(text)
            .map_err(|e| GeometryError::parse(&origin, format!("not a valid XML document: {e}")))?;
        let parsed = urdf_rs::read_from_string(&filtered)
            .map_err(|e| GeometryError::parse(&origin, format!("not a valid URDF document: {e}")))?;
        let mut warnings: Vec<String> = skipped.warning().into_iter().collect();
        let mut model = build(&parsed, &origin, src, &mut warnings)?;
        model.warnings = warnings;
        Ok(model)
    }
}

fn model_err(origin: &Origin, message: String) -> GeometryError {
    GeometryError::Model { origin: origin.clone(), message }
}

fn build(
    robot: &urdf_rs::Robot,
    origin: &Origin,
    src: MeshSource<'_>,
    warnings: &mut Vec<String>,
) -> Result<RobotModel> {
    if robot.links.is_empty() {
        return Err(model_err(origin, "the robot has no <link>".into()));
    }
    let mut link_by_name = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_by_name.insert(l.name.as_str(), i).is_some() {
            return Err(model_err(origin, format!("link '{}' is defined twice", l.name)));
        }
    }
    let mut joint_by_name = HashMap::new();
    let mut parent_joint_of: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children_of: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        if joint_by_name.insert(j.name.as_str(), ji).is_some() {
            return Err(model_err(origin, format!("joint '{}' is defined twice", j.name)));
        }
        let find = |name: &str, role: &str| {
            link_by_name.get(name).copied().ok_or_else(|| {
                model_err(origin, format!("joint '{}': {role} link '{name}' is not defined", j.name))
            })
        };
        let p = find(&j.parent.link, "parent")?;
        let c = find(&j.child.link, "child")?;
        if let Some(prev) = parent_joint_of[c] {
            return Err(model_err(
                origin,
                format!(
                    "link '{}' is the child of two joints ('{}' and '{}'); URDF must be a tree",
                    j.child.link, robot.joints[prev].name, j.name
                ),
            ));
        }
        parent_joint_of[c] = Some(ji);
        children_of[p].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| parent_joint_of[l].is_none()).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => return Err(model_err(origin, "the joints form a cycle: no root link".into())),
        many => {
            let names: Vec<&str> = many.iter().map(|&l| robot.links[l].name.as_str()).collect();
            return Err(model_err(
                origin,
                format!("the links are not connected: several root links ({})", names.join(", ")),
            ));
        }
    };
    // Depth-first preorder (children in URDF order) so that fingers are contiguous.
    let mut order = Vec::with_capacity(robot.links.len());
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        order.push(l);
        for &ji in children_of[l].iter().rev() {
            stack.push(link_by_name[robot.joints[ji].child.link.as_str()]);
        }
    }
    if order.len() != robot.links.len() {
        return Err(model_err(origin, "the joints form a cycle".into()));
    }
    let mut new_index = vec![0usize; robot.links.len()];
    for (ni, &oi) in order.iter().enumerate() {
        new_index[oi] = ni;
    }

    let mut links = Vec::with_capacity(order.len());
    for &oi in &order {
        links.push(convert_link(&robot.links[oi], origin, src, warnings)?);
    }
    let mut joints = Vec::with_capacity(order.len().saturating_sub(1));
    let mut movable = Vec::new();
    for &oi in order.iter().skip(1) {
        let ji = parent_joint_of[oi].expect("non-root links have a parent joint");
        let src = &robot.joints[ji];
        let mut joint = convert_joint(src, origin)?;
        joint.parent = new_index[link_by_name[src.parent.link.as_str()]];
        joint.child = new_index[oi];
        if joint.kind != JointKind::Fixed {
            joint.coordinate = Some(movable.len());
            movable.push(joints.len());
        }
        let idx = joints.len();
        links[joint.child].parent_joint = Some(idx);
        links[joint.parent].child_joints.push(idx);
        joints.push(joint);
    }
    let dofs = resolve_couplings(&mut joints, origin)?;
    Ok(RobotModel {
        name: robot.name.clone(),
        source: origin.file.clone(),
        links,
        joints,
        movable,
        dofs,
        warnings: Vec::new(),
    })
}

fn convert_link(
    link: &urdf_rs::Link,
    origin: &Origin,
    src: MeshSource<'_>,
    warnings: &mut Vec<String>,
) -> Result<Link> {
    let inertial = (link.inertial.mass.value > 0.0)
        .then(|| {
            let com = pose_to_isometry(&link.inertial.origin)?;
            Some(Inertial {
                mass: link.inertial.mass.value,
                center_of_mass: Point3::from(com.translation.vector),
            })
        })
        .flatten();
    let mut collisions = Vec::with_capacity(link.collision.len());
    for (i, c) in link.collision.iter().enumerate() {
        let what = format!("link '{}' <collision> {i}", link.name);
        collisions.push(convert_geometry(&c.geometry, &c.origin, c.name.clone(), &what, origin, src)?);
    }
    let mut visuals = Vec::new();
    if !src.options.skip_visuals {
        for (i, v) in link.visual.iter().enumerate() {
            // A visual never blocks loading: dexplan plans and simulates with collision geometry.
            let what = format!("link '{}' <visual> {i}", link.name);
            match convert_geometry(&v.geometry, &v.origin, v.name.clone(), &what, origin, src) {
                Ok(g) => visuals.push(g),
                Err(e) => warnings.push(format!("{e} (visual skipped)")),
            }
        }
    }
    Ok(Link {
        name: link.name.clone(),
        parent_joint: None,
        child_joints: Vec::new(),
        inertial,
        collisions,
        visuals,
    })
}

fn convert_joint(j: &urdf_rs::Joint, origin: &Origin) -> Result<Joint> {
    let kind = match j.joint_type {
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        ref other => {
            let t = format!("{other:?}").to_lowercase();
            return Err(model_err(
                origin,
                format!(
                    "joint '{}' has type '{t}', which dexplan does not support \
                     (supported: revolute, continuous, prismatic, fixed)",
                    j.name
                ),
            ));
        }
    };
    let parent_from_joint = pose_to_isometry(&j.origin)
        .ok_or_else(|| model_err(origin, format!("joint '{}': <origin> has a non-finite value", j.name)))?;
    let axis_v = Vector3::from(j.axis.xyz.0);
    let axis = if kind == JointKind::Fixed {
        Unit::try_new(axis_v, 1e-12).unwrap_or(Vector3::x_axis())
    } else {
        Unit::try_new(axis_v, 1e-12).filter(|a| a.iter().all(|v| v.is_finite())).ok_or_else(|| {
            model_err(origin, format!("joint '{}': <axis xyz> must be a non-zero finite vector", j.name))
        })?
    };
    let (lower, upper) = match kind {
        JointKind::Continuous | JointKind::Fixed => (f64::NEG_INFINITY, f64::INFINITY),
        _ => (j.limit.lower, j.limit.upper),
    };
    if lower.is_nan() || upper.is_nan() || lower > upper {
        return Err(model_err(
            origin,
            format!("joint '{}': <limit> lower {lower} is above upper {upper}", j.name),
        ));
    }
    let mimics = j.mimic.as_ref().map(|m| m.joint.clone());
    if mimics.is_some() && kind == JointKind::Fixed {
        return Err(model_err(origin, format!("joint '{}' is fixed but has a <mimic>", j.name)));
    }
    let coupling = j.mimic.as_ref().map(|m| Coupling {
        dof: usize::MAX,
        multiplier: m.multiplier.unwrap_or(1.0),
        offset: m.offset.unwrap_or(0.0),
    });
    if let Some(c) = &coupling
        && !(c.multiplier.is_finite() && c.offset.is_finite())
    {
        return Err(model_err(
            origin,
            format!("joint '{}': <mimic> multiplier/offset must be finite", j.name),
        ));
    }
    Ok(Joint {
        name: j.name.clone(),
        kind,
        parent: 0,
        child: 0,
        parent_from_joint,
        axis,
        lower,
        upper,
        effort: j.limit.effort,
        velocity: j.limit.velocity,
        coordinate: None,
        coupling,
        mimics,
    })
}

/// Assigns actuated DOFs to the non-mimic movable joints (in tree order) and
/// resolves each mimic (possibly through other mimics) to its driving DOF.
fn resolve_couplings(joints: &mut [Joint], origin: &Origin) -> Result<Vec<Dof>> {
    let by_name: HashMap<String, usize> =
        joints.iter().enumerate().map(|(i, j)| (j.name.clone(), i)).collect();
    let mut dofs = Vec::new();
    for (i, j) in joints.iter_mut().enumerate() {
        if j.kind != JointKind::Fixed && j.mimics.is_none() {
            j.coupling = Some(Coupling { dof: dofs.len(), multiplier: 1.0, offset: 0.0 });
            dofs.push(Dof { name: j.name.clone(), joint: i, lower: j.lower, upper: j.upper });
        }
    }
    for i in 0..joints.len() {
        if joints[i].mimics.is_none() {
            continue;
        }
        let (mut mult, mut off) = (1.0, 0.0);
        let mut cur = i;
        let mut steps = 0;
        loop {
            let j = &joints[cur];
            let Some(target) = &j.mimics else { break };
            let c = j.coupling.expect("mimic joints carry their written relation");
            // q_cur = c.m * q_target + c.o, and q_i = mult * q_cur + off.
            off += mult * c.offset;
            mult *= c.multiplier;
            let t = *by_name.get(target).ok_or_else(|| {
                model_err(origin, format!("joint '{}': <mimic joint='{target}'> names no joint", j.name))
            })?;
            if joints[t].kind == JointKind::Fixed {
                return Err(model_err(
                    origin,
                    format!("joint '{}': <mimic joint='{target}'> names a fixed joint", j.name),
                ));
            }
            cur = t;
            steps += 1;
            if steps > joints.len() {
                return Err(model_err(
                    origin,
                    format!("joint '{}': <mimic> relations form a cycle", joints[i].name),
                ));
            }
        }
        let dof = joints[cur].coupling.expect("driving joints have a DOF").dof;
        joints[i].coupling = Some(Coupling { dof, multiplier: mult, offset: off });
    }
    // Tighten DOF limits by the limits the mimic joints imply.
    for j in joints.iter() {
        let Some(c) = j.coupling else { continue };
        if j.mimics.is_none() || c.multiplier == 0.0 || !(j.lower.is_finite() || j.upper.is_finite()) {
            continue;
        }
        let (a, b) = ((j.lower - c.offset) / c.multiplier, (j.upper - c.offset) / c.multiplier);
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        let d = &mut dofs[c.dof];
        let (nlo, nhi) = (d.lower.max(lo), d.upper.min(hi));
        if nlo <= nhi {
            d.lower = nlo;
            d.upper = nhi;
        }
    }
    Ok(dofs)
}
