//! Helpers shared by the SDF and URDF readers: located errors, numbers, the link tree.

use super::DescriptionError;
use crate::multibody::{ContactKind, ContactSpec, Joint, JointKind, JointLimits, Link, LinkSpec, Model, ModelError};
use crate::spatial::{Pose, SpatialInertia};
use nalgebra::{Matrix3, Vector3};
use roxmltree::Node;
use std::collections::{HashMap, HashSet};

/// Namespace URI of the pamkit extension elements (`xmlns:pamkit="urn:pamkit"`).
pub(crate) const PAMKIT_NS: &str = "urn:pamkit";

/// Result of the readers.
pub(crate) type Res<T> = Result<T, DescriptionError>;

/// The text being read, named in error messages.
#[derive(Clone, Copy)]
pub(crate) struct Src<'a> {
    /// File name shown in messages.
    pub name: &'a str,
}

impl Src<'_> {
    /// An error at `node` (or at its attribute `attr`, if given and present).
    pub fn err(&self, node: Node, attr: Option<&str>, msg: impl Into<String>) -> DescriptionError {
        let pos = attr
            .and_then(|a| node.attribute_node(a))
            .map_or(node.range().start, |a| a.range().start);
        DescriptionError {
            source_name: self.name.to_string(),
            line: node.document().text_pos_at(pos).row,
            element: element_name(node),
            attribute: attr.map(str::to_string),
            message: msg.into(),
        }
    }

    /// A model-level error from [`Model::new`], reported at the `<model>`/`<robot>` element.
    pub fn model_err(&self, node: Node, e: ModelError) -> DescriptionError {
        self.err(node, None, e.to_string())
    }

    /// A required attribute.
    pub fn attr<'n>(&self, node: Node<'n, '_>, attr: &str, expected: &str) -> Res<&'n str> {
        node.attribute(attr)
            .ok_or_else(|| self.err(node, Some(attr), format!("missing: expected {expected}")))
    }

    /// A required child element.
    pub fn child<'n, 'i>(&self, node: Node<'n, 'i>, name: &str, expected: &str) -> Res<Node<'n, 'i>> {
        child(node, name).ok_or_else(|| self.err(node, None, format!("missing <{name}> element: expected {expected}")))
    }

    /// One number from the element text (`attr` = None) or an attribute.
    pub fn number(&self, node: Node, attr: Option<&str>, expected: &str) -> Res<f64> {
        self.parse(node, attr, value(node, attr).trim(), expected)
    }

    /// Parse one finite number `t` found at `node`/`attr`.
    fn parse(&self, node: Node, attr: Option<&str>, t: &str, expected: &str) -> Res<f64> {
        match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(self.err(node, attr, format!("\"{t}\" is not a number: expected {expected}"))),
        }
    }

    /// An optional numeric attribute.
    pub fn opt_number(&self, node: Node, attr: &str, expected: &str) -> Res<Option<f64>> {
        match node.attribute(attr) {
            Some(_) => self.number(node, Some(attr), expected).map(Some),
            None => Ok(None),
        }
    }

    /// Exactly `n` whitespace-separated numbers.
    pub fn numbers(&self, node: Node, attr: Option<&str>, n: usize, expected: &str) -> Res<Vec<f64>> {
        let s = value(node, attr);
        let parts: Vec<&str> = s.split_whitespace().collect();
        if parts.len() != n {
            return Err(self.err(
                node,
                attr,
                format!(
                    "\"{}\" has {} numbers: expected {n} ({expected})",
                    s.trim(),
                    parts.len()
                ),
            ));
        }
        parts.iter().map(|p| self.parse(node, attr, p, expected)).collect()
    }

    /// Three numbers as a vector.
    pub fn vec3(&self, node: Node, attr: Option<&str>, expected: &str) -> Res<Vector3<f64>> {
        let v = self.numbers(node, attr, 3, expected)?;
        Ok(Vector3::new(v[0], v[1], v[2]))
    }

    /// Three numbers normalised to a unit direction; a zero vector is an error.
    pub fn unit(&self, node: Node, attr: Option<&str>, what: &str) -> Res<Vector3<f64>> {
        let v = self.vec3(node, attr, &format!("{what} x y z, unitless"))?;
        let n = v.norm();
        if !(n.is_finite() && n > 1e-12) {
            return Err(self.err(
                node,
                attr,
                format!("{what} has zero length: expected a direction x y z"),
            ));
        }
        Ok(v / n)
    }

    /// `pose` if its rotation is finite: angles beyond about 1e154 rad overflow the
    /// rotation's exponential map into NaN.
    pub fn finite_rotation(&self, node: Node, attr: Option<&str>, pose: Pose) -> Res<Pose> {
        if pose.rot.iter().all(|x| x.is_finite()) {
            return Ok(pose);
        }
        Err(self.err(
            node,
            attr,
            "roll pitch yaw give no finite rotation: expected angles in rad (|angle| < 1e150)",
        ))
    }

    /// A link mass in the plausible range ([`crate::plausibility`]).
    pub fn mass(&self, node: Node, attr: Option<&str>) -> Res<f64> {
        let m = self.number(node, attr, "the link mass in kg")?;
        crate::plausibility::check(crate::plausibility::Quantity::LinkMass, m).map_err(|e| self.err(node, attr, e))
    }

    /// The `type` of a joint as a kind and whether it may have position limits.
    pub fn joint_kind(&self, node: Node) -> Res<(JointKind, bool)> {
        match self.attr(node, "type", "the joint type")?.trim() {
            "revolute" => Ok((JointKind::Revolute, true)),
            "continuous" => Ok((JointKind::Revolute, false)),
            "prismatic" => Ok((JointKind::Prismatic, true)),
            "fixed" => Ok((JointKind::Fixed, false)),
            other => Err(self.err(
                node,
                Some("type"),
                format!("joint type \"{other}\" is not supported: expected revolute, continuous, prismatic or fixed"),
            )),
        }
    }

    /// A contact's kind from its `type` attribute and optional world-axis element.
    pub fn contact_kind(&self, node: Node, axis: Option<(Node, Option<&str>)>) -> Res<ContactKind> {
        match (self.attr(node, "type", "the contact type, point or pin")?.trim(), axis) {
            ("point", None) => Ok(ContactKind::Point),
            ("point", Some((a, _))) => Err(self.err(
                a,
                None,
                "a point contact has no axis: remove <axis> or use type \"pin\"",
            )),
            ("pin", Some((a, attr))) => Ok(ContactKind::Pin {
                axis: self.unit(a, attr, "pin axis in world coordinates")?,
            }),
            ("pin", None) => Err(self.err(
                node,
                None,
                "missing <axis> element: expected the pin axis in world coordinates",
            )),
            (other, _) => Err(self.err(
                node,
                Some("type"),
                format!("contact type \"{other}\" is not supported: expected point or pin"),
            )),
        }
    }

    /// Limits from optional (element, attribute) values of lower, upper, effort, velocity;
    /// `negative_unlimited` maps negative effort/velocity to ∞ (SDF's convention).
    pub fn limits(
        &self,
        node: Node,
        kind: JointKind,
        vals: [Option<(Node, Option<&str>)>; 4],
        negative_unlimited: bool,
    ) -> Res<JointLimits> {
        let (pos, eff, vel) = if kind == JointKind::Prismatic {
            ("m", "N", "m/s")
        } else {
            ("rad", "N·m", "rad/s")
        };
        let what = [
            format!("the lower position limit in {pos}"),
            format!("the upper position limit in {pos}"),
            format!("the maximum effort in {eff}"),
            format!("the maximum speed in {vel}"),
        ];
        let mut out = [f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY, f64::INFINITY];
        for (k, v) in vals.iter().enumerate() {
            let Some((n, a)) = *v else { continue };
            let x = self.number(n, a, &what[k])?;
            out[k] = match (k >= 2 && x < 0.0, negative_unlimited) {
                (true, true) => f64::INFINITY,
                (true, false) => {
                    return Err(self.err(n, a, format!("{x} is negative: expected {} (≥ 0)", what[k])));
                }
                _ => x,
            };
        }
        if out[0] > out[1] {
            return Err(self.err(
                node,
                None,
                format!("lower limit {} exceeds upper limit {} {pos}", out[0], out[1]),
            ));
        }
        Ok(JointLimits {
            lower: out[0],
            upper: out[1],
            effort: out[2],
            velocity: out[3],
        })
    }
}

/// The element name as written, with the `pamkit:` prefix for extension elements.
fn element_name(node: Node) -> String {
    let t = node.tag_name();
    match t.namespace().and_then(|ns| node.lookup_prefix(ns)) {
        Some(p) if !p.is_empty() => format!("{p}:{}", t.name()),
        _ => t.name().to_string(),
    }
}

/// Text of an attribute, or of the element's text children when `attr` is None.
pub(crate) fn value(node: Node, attr: Option<&str>) -> String {
    match attr {
        Some(a) => node.attribute(a).unwrap_or("").to_string(),
        None => node
            .children()
            .filter(|c| c.is_text())
            .filter_map(|c| c.text())
            .collect(),
    }
}

/// First child element with this local name and no namespace.
pub(crate) fn child<'n, 'i>(node: Node<'n, 'i>, name: &str) -> Option<Node<'n, 'i>> {
    elements(node, name).next()
}

/// Child elements with this local name and no namespace.
pub(crate) fn elements<'n, 'i>(node: Node<'n, 'i>, name: &str) -> impl Iterator<Item = Node<'n, 'i>> {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().namespace().is_none() && c.tag_name().name() == name)
}

/// pamkit extension children; anything but `<pamkit:contact>` is an error.
pub(crate) fn contacts<'n, 'i>(src: Src, node: Node<'n, 'i>) -> Res<Vec<Node<'n, 'i>>> {
    let mut out = Vec::new();
    for c in node
        .children()
        .filter(|c| c.is_element() && c.tag_name().namespace() == Some(PAMKIT_NS))
    {
        if c.tag_name().name() != "contact" {
            return Err(src.err(c, None, "unknown pamkit extension element: expected <pamkit:contact>"));
        }
        out.push(c);
    }
    Ok(out)
}

/// Symmetric inertia matrix from ixx, ixy, ixz, iyy, iyz, izz (kg·m²).
pub(crate) fn inertia_matrix(i: [f64; 6]) -> Matrix3<f64> {
    Matrix3::new(i[0], i[1], i[2], i[1], i[3], i[4], i[2], i[4], i[5])
}

/// Body inertia in the link frame from the inertial frame pose: COM = p, I = R I Rᵀ.
pub(crate) fn body_inertia(mass: f64, frame: &Pose, i: Matrix3<f64>) -> SpatialInertia {
    SpatialInertia::new(mass, frame.trans, frame.rot * i * frame.rot.transpose())
}

/// Links and joints collected while reading, with checks that need element positions.
pub(crate) struct Tree<'a> {
    src: Src<'a>,
    links: Vec<Link>,
    index: HashMap<String, usize>,
    /// Parent joint of each link: parent index (None = world) and the joint.
    joints: Vec<Option<(Option<usize>, Joint)>>,
    joint_names: HashSet<String>,
}

impl<'a> Tree<'a> {
    /// An empty tree.
    pub fn new(src: Src<'a>) -> Self {
        Tree {
            src,
            links: Vec::new(),
            index: HashMap::new(),
            joints: Vec::new(),
            joint_names: HashSet::new(),
        }
    }

    /// Add a link read from `node`; names must be unique.
    pub fn add_link(&mut self, node: Node, link: Link) -> Res<usize> {
        if self.index.contains_key(&link.name) {
            return Err(self
                .src
                .err(node, Some("name"), format!("duplicate link name \"{}\"", link.name)));
        }
        self.index.insert(link.name.clone(), self.links.len());
        self.links.push(link);
        self.joints.push(None);
        Ok(self.links.len() - 1)
    }

    /// The link a reference names (element text or attribute), or an error there.
    pub fn link(&self, node: Node, attr: Option<&str>) -> Res<usize> {
        let name = value(node, attr);
        let name = name.trim();
        self.index.get(name).copied().ok_or_else(|| {
            self.src.err(
                node,
                attr,
                format!("unknown link \"{name}\": expected the name of a <link> in this model"),
            )
        })
    }

    /// Name of link `i`.
    pub fn name(&self, i: usize) -> String {
        self.links[i].name.clone()
    }

    /// Add the joint read from `node` from `parent` (None = world) to `child`.
    pub fn add_joint(&mut self, node: Node, parent: Option<usize>, child: usize, joint: Joint) -> Res<()> {
        let err = |m: String| Err(self.src.err(node, None, m));
        if self.joint_names.contains(&joint.name) {
            return Err(self
                .src
                .err(node, Some("name"), format!("duplicate joint name \"{}\"", joint.name)));
        }
        if parent == Some(child) {
            return err(format!(
                "joint \"{}\" connects link \"{}\" to itself",
                joint.name, self.links[child].name
            ));
        }
        if let Some((_, j)) = &self.joints[child] {
            return err(format!(
                "link \"{}\" already has parent joint \"{}\": a link can have only one parent (close loops with a contact)",
                self.links[child].name, j.name
            ));
        }
        self.joint_names.insert(joint.name.clone());
        self.joints[child] = Some((parent, joint));
        Ok(())
    }

    /// Build the model; a root without a world joint floats, with `root_home(i)` as its home.
    pub fn finish(
        self,
        node: Node,
        name: &str,
        root_home: impl Fn(usize) -> Pose,
        contacts: Vec<ContactSpec>,
    ) -> Res<Model> {
        let roots: Vec<usize> = (0..self.links.len())
            .filter(|&i| matches!(self.joints[i], None | Some((None, _))))
            .collect();
        if roots.len() > 1 {
            let names = roots.iter().map(|&i| self.links[i].name.clone()).collect();
            return Err(self.src.model_err(node, ModelError::ManyRoots(names)));
        }
        let specs = self
            .links
            .into_iter()
            .zip(self.joints)
            .enumerate()
            .map(|(i, (link, j))| {
                let (parent, joint) = j.unwrap_or_else(|| {
                    (
                        None,
                        Joint {
                            name: "floating_base".into(),
                            kind: JointKind::Floating,
                            axis: Vector3::z(),
                            origin: Vector3::zeros(),
                            home: root_home(i),
                            limits: None,
                        },
                    )
                });
                (link, parent, joint)
            })
            .collect::<Vec<_>>();
        let names: Vec<String> = specs.iter().map(|s| s.0.name.clone()).collect();
        let specs = specs
            .into_iter()
            .map(|(link, parent, joint)| LinkSpec {
                link,
                parent: parent.map(|p| names[p].clone()),
                joint,
            })
            .collect();
        Model::new(name, specs, contacts).map_err(|e| self.src.model_err(node, e))
    }
}
