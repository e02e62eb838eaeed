//! URDF reader: links, joints (origin = child frame in parent frame) and pamkit contacts.

use super::xml::{Res, Src, Tree, body_inertia, child, contacts, elements, inertia_matrix, value};
use crate::multibody::{ContactSpec, Joint, JointKind, Link, Model};
use crate::spatial::{Pose, SpatialInertia};
use nalgebra::Vector3;
use roxmltree::Node;

/// Read the model from a parsed `<robot>` root element.
pub(crate) fn read(src: Src, robot: Node) -> Res<Model> {
    let name = src.attr(robot, "name", "the robot name")?;
    let mut tree = Tree::new(src);
    for l in elements(robot, "link") {
        let lname = src.attr(l, "name", "the link name")?;
        if lname != "world" {
            tree.add_link(
                l,
                Link {
                    name: lname.to_string(),
                    inertia: inertial(src, l)?,
                },
            )?;
        }
    }
    for j in elements(robot, "joint") {
        joint(src, &mut tree, j)?;
    }
    let mut specs = Vec::new();
    for c in contacts(src, robot)? {
        let link = tree.name(tree.link(c, Some("link"))?);
        let point = origin(src, c)?.trans;
        let axis = child(c, "axis").map(|a| (a, Some("xyz")));
        specs.push(ContactSpec {
            name: src.attr(c, "name", "the contact name")?.to_string(),
            link,
            point,
            kind: src.contact_kind(c, axis)?,
        });
    }
    tree.finish(robot, name, |_| Pose::identity(), specs)
}

/// The `<origin xyz rpy>` child of `node`; missing parts are zero.
fn origin(src: Src, node: Node) -> Res<Pose> {
    let Some(o) = child(node, "origin") else {
        return Ok(Pose::identity());
    };
    let part = |a: &str, what: &str| match o.attribute(a) {
        Some(_) => src.vec3(o, Some(a), what),
        None => Ok(Vector3::zeros()),
    };
    let pose = Pose::from_xyz_rpy(part("xyz", "x y z in m")?, part("rpy", "roll pitch yaw in rad")?);
    src.finite_rotation(o, Some("rpy"), pose)
}

/// The link's `<inertial>`: mass, COM and inertia rotated into the link frame.
fn inertial(src: Src, link: Node) -> Res<SpatialInertia> {
    let inn = src.child(link, "inertial", "the link's <inertial> with its <mass value> in kg")?;
    let frame = origin(src, inn)?;
    let m = src.child(inn, "mass", "the link mass in kg")?;
    src.attr(m, "value", "the link mass in kg")?;
    let mass = src.mass(m, Some("value"))?;
    let mut i = [0.0; 6];
    if let Some(node) = child(inn, "inertia") {
        for (k, a) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().enumerate() {
            i[k] = src
                .opt_number(node, a, "a moment of inertia about the COM in kg·m²")?
                .unwrap_or(0.0);
        }
    }
    Ok(body_inertia(mass, &frame, inertia_matrix(i)))
}

/// Read one `<joint>`: home = origin, axis in the child frame, axis through the child origin.
fn joint(src: Src, tree: &mut Tree, j: Node) -> Res<()> {
    let name = src.attr(j, "name", "the joint name")?.to_string();
    let (kind, limited) = src.joint_kind(j)?;
    let pnode = src.child(j, "parent", "<parent link=\"...\"/>")?;
    src.attr(pnode, "link", "the parent link name (or world)")?;
    let cnode = src.child(j, "child", "<child link=\"...\"/>")?;
    src.attr(cnode, "link", "the child link name")?;
    let child_i = tree.link(cnode, Some("link"))?;
    let parent = match value(pnode, Some("link")).trim() {
        "world" => None,
        _ => Some(tree.link(pnode, Some("link"))?),
    };
    let axis = match child(j, "axis").filter(|_| kind != JointKind::Fixed) {
        Some(a) if a.has_attribute("xyz") => src.unit(a, Some("xyz"), "joint axis")?,
        _ => Vector3::x(),
    };
    let limits = match child(j, "limit").filter(|_| limited) {
        Some(l) => {
            let v = ["lower", "upper", "effort", "velocity"].map(|a| l.has_attribute(a).then_some((l, Some(a))));
            Some(src.limits(l, kind, v, false)?)
        }
        None => None,
    };
    let home = origin(src, j)?;
    let joint = Joint {
        name,
        kind,
        axis,
        origin: Vector3::zeros(),
        home,
        limits,
    };
    tree.add_joint(j, parent, child_i, joint)
}
