//! The immutable description of a rigid multibody tree (links, joints, contact points).

use crate::spatial::{Pose, SpatialInertia, Twist, stack};
use nalgebra::Vector3;

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

/// How a link moves relative to its parent (or the world, for the root).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// No relative motion (0 DOF).
    Fixed,
    /// Rotation about an axis (1 DOF, rad).
    Revolute,
    /// Translation along an axis (1 DOF, m).
    Prismatic,
    /// Free motion of the root in space (6 DOF: body twist of the root).
    Floating,
}

impl JointKind {
    /// Degrees of freedom of this kind of joint.
    pub fn dof(self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Revolute | JointKind::Prismatic => 1,
            JointKind::Floating => 6,
        }
    }

    /// Lower-case name as in SDF/URDF.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Fixed => "fixed",
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
            JointKind::Floating => "floating",
        }
    }
}

/// Joint limits as read from SDF/URDF (SI units; not enforced by the dynamics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit, rad or m.
    pub lower: f64,
    /// Upper position limit, rad or m.
    pub upper: f64,
    /// Maximum effort, N·m or N (infinite when absent).
    pub effort: f64,
    /// Maximum speed, rad/s or m/s (infinite when absent).
    pub velocity: f64,
}

/// A joint connecting a link {i} to its parent {λ(i)}.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint name (unique in the model).
    pub name: String,
    /// Joint type.
    pub kind: JointKind,
    /// Unit axis in the child frame {i}.
    pub axis: Vector3<f64>,
    /// A point on the joint axis in the child frame {i}, m.
    pub origin: Vector3<f64>,
    /// Home transform `M_{λ,i}`: the child frame in the parent frame at zero joint position.
    pub home: Pose,
    /// Position/effort limits, if the file gave them.
    pub limits: Option<JointLimits>,
}

impl Joint {
    /// Screw axis `A_i` in the child frame: (a, −a × q) for a revolute, (0, a) for a prismatic joint (thesis §4.4).
    pub fn screw(&self) -> Twist {
        match self.kind {
            JointKind::Revolute => stack(&self.axis, &(-self.axis.cross(&self.origin))),
            JointKind::Prismatic => stack(&Vector3::zeros(), &self.axis),
            JointKind::Fixed | JointKind::Floating => Twist::zeros(),
        }
    }
}

/// A link: a rigid body with its frame {i}.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Link name (unique in the model).
    pub name: String,
    /// Mass, centre of mass and inertia in the link frame.
    pub inertia: SpatialInertia,
}

/// What a contact constrains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactKind {
    /// The point cannot move: 3 constraints (world x, y, z force).
    Point,
    /// A pin joint to the ground about a world axis: the point is fixed and the link
    /// can only rotate about `axis` (3 forces + 2 moments).
    Pin {
        /// Unit pin axis in world coordinates.
        axis: Vector3<f64>,
    },
}

impl ContactKind {
    /// Number of scalar constraints (rows of the contact Jacobian).
    pub fn rows(&self) -> usize {
        match self {
            ContactKind::Point => 3,
            ContactKind::Pin { .. } => 5,
        }
    }
}

/// A named point on a link that can be held to the ground (e.g. a foot).
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Contact name, e.g. `foot_r`.
    pub name: String,
    /// Index of the link carrying the point.
    pub link: usize,
    /// The point in the link frame, m.
    pub point: Vector3<f64>,
    /// What the contact constrains.
    pub kind: ContactKind,
}

/// A link as handed to [`Model::new`]: parents by name, in any order.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSpec {
    /// The link.
    pub link: Link,
    /// Name of the parent link; `None` for the root (attached to the world by `joint`).
    pub parent: Option<String>,
    /// The joint from the parent (or world) to this link.
    pub joint: Joint,
}

/// A contact as handed to [`Model::new`], naming its link.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSpec {
    /// Contact name.
    pub name: String,
    /// Link name.
    pub link: String,
    /// Point in the link frame, m.
    pub point: Vector3<f64>,
    /// What the contact constrains.
    pub kind: ContactKind,
}

/// Why a set of links does not make a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// No link has no parent.
    #[error("the links form no tree: every link has a parent (is there a cycle?)")]
    NoRoot,
    /// More than one link has no parent.
    #[error("more than one root link: {0:?}; join them with joints so one link is the root")]
    ManyRoots(Vec<String>),
    /// Two links share a name.
    #[error("duplicate link name \"{0}\"")]
    DuplicateLink(String),
    /// Two joints share a name.
    #[error("duplicate joint name \"{0}\"")]
    DuplicateJoint(String),
    /// A parent or contact names a link that does not exist.
    #[error("{what} refers to unknown link \"{name}\"")]
    UnknownLink {
        /// Who refers to it.
        what: String,
        /// The missing name.
        name: String,
    },
    /// Some links are not reachable from the root (a cycle).
    #[error("links {0:?} are not connected to the root (a kinematic loop must be closed with a contact, not a joint)")]
    Unreachable(Vec<String>),
    /// A floating joint anywhere but at the root.
    #[error("joint \"{0}\" is floating but is not the root's joint")]
    FloatingNotRoot(String),
    /// A bad physical value.
    #[error("{what}: {detail}")]
    BadValue {
        /// Which item.
        what: String,
        /// What is wrong with it.
        detail: String,
    },
}

/// A rigid multibody tree in topological order (parents before children).
///
/// Velocities are `v = [root twist (6, if floating) | one rate per 1-DOF joint]`; the
/// floating root's twist is its body twist (ω, v) in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Model name.
    pub name: String,
    /// Links, parents before children; link 0 is the root.
    pub links: Vec<Link>,
    /// `joints[i]` connects `parent[i]` (or the world) to link i.
    pub joints: Vec<Joint>,
    /// Parent link index; `None` for the root.
    pub parent: Vec<Option<usize>>,
    /// Children of each link.
    pub children: Vec<Vec<usize>>,
    /// Screw axis `A_i` of each joint in its child frame.
    pub screws: Vec<Twist>,
    /// Index of joint i's first velocity coordinate in `v`.
    pub v_index: Vec<usize>,
    /// Index of joint i's position in `Configuration::q` (1-DOF joints only).
    pub q_index: Vec<Option<usize>>,
    /// Total number of velocity coordinates.
    pub nv: usize,
    /// Number of 1-DOF joint positions.
    pub nq: usize,
    /// Contact points that may be held to the ground.
    pub contacts: Vec<Contact>,
    /// Gravity in the world frame, m/s².
    pub gravity: Vector3<f64>,
}

/// A configuration: the floating root's pose (ignored for a fixed root) and the 1-DOF joint positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// Pose of the root link frame in the world, `T_{0,root}`.
    pub base: Pose,
    /// Positions of the 1-DOF joints, in `Model::q_index` order (rad or m).
    pub q: Vec<f64>,
}

impl Model {
    /// Build a model from links in any order; checks names, a single root and a tree.
    pub fn new(name: &str, specs: Vec<LinkSpec>, contacts: Vec<ContactSpec>) -> Result<Model, ModelError> {
        let mut seen = std::collections::HashSet::new();
        let mut seen_j = std::collections::HashSet::new();
        for s in &specs {
            if !seen.insert(s.link.name.clone()) {
                return Err(ModelError::DuplicateLink(s.link.name.clone()));
            }
            if !seen_j.insert(s.joint.name.clone()) {
                return Err(ModelError::DuplicateJoint(s.joint.name.clone()));
            }
            check_link(&s.link)?;
            check_joint(&s.joint)?;
        }
        for s in &specs {
            if let Some(p) = &s.parent
                && !seen.contains(p)
            {
                return Err(ModelError::UnknownLink {
                    what: format!("joint \"{}\" (parent of link \"{}\")", s.joint.name, s.link.name),
                    name: p.clone(),
                });
            }
        }
        let roots: Vec<usize> = (0..specs.len()).filter(|&i| specs[i].parent.is_none()).collect();
        match roots.len() {
            0 => return Err(ModelError::NoRoot),
            1 => {}
            _ => {
                return Err(ModelError::ManyRoots(
                    roots.iter().map(|&i| specs[i].link.name.clone()).collect(),
                ));
            }
        }
        // Depth-first order from the root, keeping file order among siblings, so each
        // chain (e.g. a leg) stays contiguous and parents precede children.
        let mut order = Vec::with_capacity(specs.len());
        let mut stack = vec![roots[0]];
        while let Some(k) = stack.pop() {
            if order.contains(&k) {
                continue;
            }
            order.push(k);
            let name = specs[k].link.name.as_str();
            let kids: Vec<usize> = (0..specs.len())
                .filter(|&i| specs[i].parent.as_deref() == Some(name))
                .collect();
            stack.extend(kids.into_iter().rev());
        }
        if order.len() != specs.len() {
            let missing = (0..specs.len())
                .filter(|i| !order.contains(i))
                .map(|i| specs[i].link.name.clone())
                .collect();
            return Err(ModelError::Unreachable(missing));
        }
        let mut pos = vec![0usize; specs.len()];
        for (new, &old) in order.iter().enumerate() {
            pos[old] = new;
        }
        let n = specs.len();
        let mut links = Vec::with_capacity(n);
        let mut joints = Vec::with_capacity(n);
        let mut parent = Vec::with_capacity(n);
        for &old in &order {
            let s = &specs[old];
            if s.joint.kind == JointKind::Floating && s.parent.is_some() {
                return Err(ModelError::FloatingNotRoot(s.joint.name.clone()));
            }
            links.push(s.link.clone());
            joints.push(s.joint.clone());
            parent.push(s.parent.as_ref().map(|p| {
                let old_p = specs.iter().position(|t| &t.link.name == p).unwrap_or(0);
                pos[old_p]
            }));
        }
        let mut children = vec![Vec::new(); n];
        for (i, p) in parent.iter().enumerate() {
            if let Some(p) = p {
                children[*p].push(i);
            }
        }
        let screws = joints.iter().map(Joint::screw).collect();
        let mut v_index = Vec::with_capacity(n);
        let mut q_index = Vec::with_capacity(n);
        let mut nv = 0;
        let mut nq = 0;
        for j in &joints {
            v_index.push(nv);
            nv += j.kind.dof();
            if j.kind.dof() == 1 {
                q_index.push(Some(nq));
                nq += 1;
            } else {
                q_index.push(None);
            }
        }
        let mut model = Model {
            name: name.to_string(),
            links,
            joints,
            parent,
            children,
            screws,
            v_index,
            q_index,
            nv,
            nq,
            contacts: Vec::new(),
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        };
        for c in contacts {
            let link = model.link_index(&c.link).ok_or_else(|| ModelError::UnknownLink {
                what: format!("contact \"{}\"", c.name),
                name: c.link.clone(),
            })?;
            model.contacts.push(Contact {
                name: c.name,
                link,
                point: c.point,
                kind: c.kind,
            });
        }
        Ok(model)
    }

    /// Number of links.
    pub fn n_links(&self) -> usize {
        self.links.len()
    }

    /// True when the root joint is floating.
    pub fn is_floating(&self) -> bool {
        self.joints.first().is_some_and(|j| j.kind == JointKind::Floating)
    }

    /// Index of the link called `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of the joint called `name` (joint i moves link i).
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index of the contact called `name`.
    pub fn contact_index(&self, name: &str) -> Option<usize> {
        self.contacts.iter().position(|c| c.name == name)
    }

    /// Names of the 1-DOF joints in `Configuration::q` order.
    pub fn q_names(&self) -> Vec<&str> {
        let mut names = vec![""; self.nq];
        for (i, j) in self.joints.iter().enumerate() {
            if let Some(k) = self.q_index[i] {
                names[k] = &j.name;
            }
        }
        names
    }

    /// Index in `v` of the 1-DOF joint at position index `k` of `Configuration::q`.
    pub fn v_of_q(&self, k: usize) -> usize {
        self.nv - self.nq + k
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.inertia.mass).sum()
    }

    /// The home configuration: every joint at 0, a floating root at its home pose.
    pub fn neutral(&self) -> Configuration {
        let base = if self.is_floating() {
            self.joints[0].home
        } else {
            Pose::identity()
        };
        Configuration {
            base,
            q: vec![0.0; self.nq],
        }
    }

    /// Total number of contact constraint rows if all `active` contacts are held.
    pub fn contact_rows(&self, active: &[usize]) -> usize {
        active.iter().map(|&c| self.contacts[c].kind.rows()).sum()
    }
}

fn check_link(l: &Link) -> Result<(), ModelError> {
    let bad = |detail: String| {
        Err(ModelError::BadValue {
            what: format!("link \"{}\"", l.name),
            detail,
        })
    };
    let m = l.inertia.mass;
    if !(m.is_finite() && m > 0.0) {
        return bad(format!("mass {m} kg: expected a positive mass in kg"));
    }
    let i = &l.inertia.inertia_com;
    if i.iter().any(|x| !x.is_finite()) || (i - i.transpose()).abs().max() > 1e-9 * (1.0 + i.abs().max()) {
        return bad("inertia is not a finite symmetric matrix".into());
    }
    let eig = i.symmetric_eigenvalues();
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    let tol = 1e-12 * (a.abs() + b.abs() + c.abs() + 1e-30);
    if a < -tol || b < -tol || c < -tol || a + b < c - tol || a + c < b - tol || b + c < a - tol {
        return bad(format!(
            "principal inertias {a:.6e}, {b:.6e}, {c:.6e} kg·m² are not physical (each must be ≥ 0 and no larger than the sum of the other two)"
        ));
    }
    if l.inertia.com.iter().any(|x| !x.is_finite()) {
        return bad("centre of mass is not finite".into());
    }
    Ok(())
}

fn check_joint(j: &Joint) -> Result<(), ModelError> {
    if matches!(j.kind, JointKind::Revolute | JointKind::Prismatic) {
        let n = j.axis.norm();
        if !n.is_finite() || (n - 1.0).abs() > 1e-9 {
            return Err(ModelError::BadValue {
                what: format!("joint \"{}\"", j.name),
                detail: format!("axis has length {n}: expected a unit vector"),
            });
        }
    }
    Ok(())
}
