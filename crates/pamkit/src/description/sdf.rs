//! SDF 1.6 reader: the first `<model>`, its links, joints and pamkit contacts.

use super::xml::{Res, Src, Tree, body_inertia, child, contacts, elements, inertia_matrix, value};
use crate::multibody::{ContactSpec, Joint, JointKind, Link, Model};
use crate::spatial::Pose;
use nalgebra::Vector3;
use roxmltree::Node;

/// Read the model from a parsed `<sdf>` root element.
pub(crate) fn read(src: Src, root: Node) -> Res<Model> {
    let model = src.child(root, "model", "a <model> element (SDF 1.6)")?;
    let name = src.attr(model, "name", "the model name")?;
    let mut tree = Tree::new(src);
    let mut poses = Vec::new();
    for l in elements(model, "link") {
        let lname = src.attr(l, "name", "the link name")?;
        poses.push(pose(src, l, "the model frame")?);
        let inertia = inertial(src, l)?;
        tree.add_link(
            l,
            Link {
                name: lname.to_string(),
                inertia,
            },
        )?;
    }
    for j in elements(model, "joint") {
        joint(src, &mut tree, j, &poses)?;
    }
    let mut specs = Vec::new();
    for c in contacts(src, model)? {
        let link = tree.name(tree.link(c, Some("link"))?);
        let point = pose(src, c, "the link frame")?.trans;
        let axis = child(c, "axis").map(|a| (a, None));
        specs.push(ContactSpec {
            name: src.attr(c, "name", "the contact name")?.to_string(),
            link,
            point,
            kind: src.contact_kind(c, axis)?,
        });
    }
    tree.finish(model, name, |i| poses[i], specs)
}

/// The `<pose>` child of `node` (identity when absent); `frame` names the SDF 1.6 default frame.
fn pose(src: Src, node: Node, frame: &str) -> Res<Pose> {
    let Some(p) = child(node, "pose") else {
        return Ok(Pose::identity());
    };
    for a in ["relative_to", "frame"] {
        if p.attribute(a).is_some_and(|v| !v.trim().is_empty()) {
            return Err(src.err(
                p,
                Some(a),
                format!("poses relative to other frames are not supported: remove the attribute and give the pose in {frame}"),
            ));
        }
    }
    let v = src.numbers(p, None, 6, "x y z in m, then roll pitch yaw in rad")?;
    let pose = Pose::from_xyz_rpy(Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5]));
    src.finite_rotation(p, None, pose)
}

/// The link's `<inertial>`: mass, COM and inertia rotated into the link frame.
fn inertial(src: Src, link: Node) -> Res<crate::spatial::SpatialInertia> {
    let inn = src.child(link, "inertial", "the link's <inertial> with its <mass> in kg")?;
    let frame = pose(src, inn, "the link frame")?;
    let mass = src.mass(src.child(inn, "mass", "the link mass in kg")?, None)?;
    let mut i = [0.0; 6];
    if let Some(node) = child(inn, "inertia") {
        for (k, n) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().enumerate() {
            if let Some(e) = child(node, n) {
                i[k] = src.number(e, None, "a moment of inertia about the COM in kg·m²")?;
            }
        }
    }
    Ok(body_inertia(mass, &frame, inertia_matrix(i)))
}

/// Read one `<joint>`: home = X_parent⁻¹ X_child, axis and origin in the child frame.
fn joint(src: Src, tree: &mut Tree, j: Node, poses: &[Pose]) -> Res<()> {
    let name = src.attr(j, "name", "the joint name")?.to_string();
    let (kind, limited) = src.joint_kind(j)?;
    let pnode = src.child(j, "parent", "the parent link name (or world)")?;
    let child_i = tree.link(src.child(j, "child", "the child link name")?, None)?;
    let parent = match value(pnode, None).trim() {
        "world" => None,
        _ => Some(tree.link(pnode, None)?),
    };
    let x_child = poses[child_i];
    let home = parent.map_or(x_child, |p| poses[p].inverse().compose(&x_child));
    let x_joint = pose(src, j, "the child link frame")?;
    let mut axis = Vector3::z();
    let mut model_frame = false;
    let mut limits = None;
    if let Some(a) = child(j, "axis").filter(|_| kind != JointKind::Fixed) {
        if let Some(u) = child(a, "use_parent_model_frame") {
            model_frame = match value(u, None).trim() {
                "true" | "1" => true,
                "false" | "0" => false,
                t => {
                    return Err(src.err(u, None, format!("\"{t}\" is not a boolean: expected true or false")));
                }
            };
        }
        if let Some(x) = child(a, "xyz") {
            if x.attribute("expressed_in").is_some_and(|v| !v.trim().is_empty()) {
                return Err(src.err(
                    x,
                    Some("expressed_in"),
                    "not supported: use <use_parent_model_frame> (SDF 1.6)",
                ));
            }
            axis = src.unit(x, None, "joint axis")?;
        }
        if let (true, Some(l)) = (limited, child(a, "limit")) {
            let v = ["lower", "upper", "effort", "velocity"].map(|n| child(l, n).map(|e| (e, None)));
            limits = Some(src.limits(l, kind, v, true)?);
        }
    }
    let axis = if model_frame {
        x_child.rot.transpose() * axis
    } else {
        x_joint.rot * axis
    };
    let joint = Joint {
        name,
        kind,
        axis: axis.normalize(),
        origin: x_joint.trans,
        home,
        limits,
    };
    tree.add_joint(j, parent, child_i, joint)
}
