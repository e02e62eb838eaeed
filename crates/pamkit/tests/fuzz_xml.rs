//! Fuzz tests of the robot-description loaders: SDF (`parse_sdf`), URDF (`parse_urdf`) and the
//! sniffing `parse_robot`, with structure-aware edits of the built-in robot's files (drop or
//! duplicate elements, rename them, change or drop attributes, replace element text) and raw
//! edits. An accepted model must hold finite numbers and, with the built-in actuation,
//! prepare a finite start state.

mod fuzz_common;

use fuzz_common::*;
use pamkit::description::actuation::{JUMPING_ROBOT_ACTUATION, parse_actuation};
use pamkit::description::{DescriptionError, parse_robot, parse_sdf, parse_urdf};
use pamkit::model::Robot;
use pamkit::multibody::Model;
use pamkit::sim::{Scenario, prepare};
use proptest::prelude::*;
use proptest::sample::select;

const SDF: &str = include_str!("../../../models/jumping_robot.sdf");
const URDF: &str = include_str!("../../../models/jumping_robot.urdf");

/// An element as the mutations see it: qualified name, attributes, text, children.
#[derive(Debug, Clone, PartialEq)]
struct El {
    name: String,
    attrs: Vec<(String, String)>,
    text: String,
    kids: Vec<El>,
}

impl El {
    /// The element tree of a parsed node (namespace declarations become attributes).
    fn from(node: roxmltree::Node, root: bool) -> El {
        let t = node.tag_name();
        let name = match t.namespace().and_then(|ns| node.lookup_prefix(ns)) {
            Some(p) if !p.is_empty() => format!("{p}:{}", t.name()),
            _ => t.name().to_string(),
        };
        let mut attrs: Vec<(String, String)> = Vec::new();
        if root {
            for ns in node.namespaces() {
                let key = ns.name().map_or("xmlns".to_string(), |p| format!("xmlns:{p}"));
                attrs.push((key, ns.uri().to_string()));
            }
        }
        attrs.extend(node.attributes().map(|a| (a.name().to_string(), a.value().to_string())));
        El {
            name,
            attrs,
            text: node
                .children()
                .filter(|c| c.is_text())
                .filter_map(|c| c.text())
                .collect(),
            kids: node
                .children()
                .filter(|c| c.is_element())
                .map(|c| El::from(c, false))
                .collect(),
        }
    }

    fn write(&self, out: &mut String) {
        out.push('<');
        out.push_str(&self.name);
        for (k, v) in &self.attrs {
            out.push_str(&format!(" {k}=\"{}\"", escape(v)));
        }
        out.push('>');
        out.push_str(&escape(&self.text));
        for k in &self.kids {
            k.write(out);
        }
        out.push_str(&format!("</{}>", self.name));
    }

    /// Number of elements in the tree.
    fn count(&self) -> usize {
        1 + self.kids.iter().map(El::count).sum::<usize>()
    }

    /// The `i`-th element in document order.
    fn nth_mut(&mut self, i: usize) -> Option<&mut El> {
        if i == 0 {
            return Some(self);
        }
        let mut i = i - 1;
        for k in &mut self.kids {
            let n = k.count();
            if i < n {
                return k.nth_mut(i);
            }
            i -= n;
        }
        None
    }

    fn nth(&self, i: usize) -> Option<&El> {
        if i == 0 {
            return Some(self);
        }
        let mut i = i - 1;
        for k in &self.kids {
            let n = k.count();
            if i < n {
                return k.nth(i);
            }
            i -= n;
        }
        None
    }

    /// The parent of the `i`-th element (i ≥ 1) and its index among the parent's children.
    fn parent_of(&mut self, i: usize) -> Option<(&mut El, usize)> {
        let mut i = i.checked_sub(1)?;
        let mut at = None;
        for (j, k) in self.kids.iter().enumerate() {
            let n = k.count();
            if i < n {
                at = Some((j, i));
                break;
            }
            i -= n;
        }
        let (j, i) = at?;
        if i == 0 {
            Some((self, j))
        } else {
            self.kids[j].parent_of(i)
        }
    }

    fn vocabulary(&self, names: &mut Vec<String>, attrs: &mut Vec<String>, values: &mut Vec<String>) {
        let add = |list: &mut Vec<String>, s: &str| {
            if !list.iter().any(|x| x == s) {
                list.push(s.to_string());
            }
        };
        add(names, &self.name);
        for (k, v) in &self.attrs {
            add(attrs, k);
            add(values, v);
        }
        add(values, self.text.trim());
        for k in &self.kids {
            k.vocabulary(names, attrs, values);
        }
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One structure-aware edit; `usize`s pick elements and attributes modulo their count.
#[derive(Debug, Clone)]
enum XmlOp {
    Drop(usize),
    Duplicate(usize),
    Rename(usize, String),
    SetAttr(usize, usize, String),
    AddAttr(usize, String, String),
    DropAttr(usize, usize),
    SetText(usize, String),
    Move(usize, usize),
}

fn apply(root: &mut El, ops: &[XmlOp]) {
    for op in ops {
        let n = root.count();
        let pick = |i: usize| 1 + i % (n - 1).max(1);
        match op {
            XmlOp::Drop(i) => {
                if let Some((p, j)) = root.parent_of(pick(*i)) {
                    p.kids.remove(j);
                }
            }
            XmlOp::Duplicate(i) => {
                if let Some((p, j)) = root.parent_of(pick(*i)) {
                    let c = p.kids[j].clone();
                    p.kids.insert(j + 1, c);
                }
            }
            XmlOp::Rename(i, name) => {
                if let Some(e) = root.nth_mut(i % n) {
                    e.name = name.clone();
                }
            }
            XmlOp::SetAttr(i, k, v) => {
                if let Some(e) = root.nth_mut(i % n)
                    && !e.attrs.is_empty()
                {
                    let k = k % e.attrs.len();
                    e.attrs[k].1 = v.clone();
                }
            }
            XmlOp::AddAttr(i, k, v) => {
                if let Some(e) = root.nth_mut(i % n)
                    && !e.attrs.iter().any(|(a, _)| a == k)
                {
                    e.attrs.push((k.clone(), v.clone()));
                }
            }
            XmlOp::DropAttr(i, k) => {
                if let Some(e) = root.nth_mut(i % n)
                    && !e.attrs.is_empty()
                {
                    let k = k % e.attrs.len();
                    e.attrs.remove(k);
                }
            }
            XmlOp::SetText(i, t) => {
                if let Some(e) = root.nth_mut(i % n) {
                    e.text = t.clone();
                }
            }
            XmlOp::Move(i, j) => {
                let from = pick(*i);
                let Some(moved) = root.nth(from).cloned() else { continue };
                if let Some((p, k)) = root.parent_of(from) {
                    p.kids.remove(k);
                }
                let n = root.count();
                if let Some(e) = root.nth_mut(j % n) {
                    e.kids.push(moved);
                }
            }
        }
    }
}

/// Texts for attributes and elements: number lists of 0–7 numbers (ordinary, zero, negative,
/// huge, NaN-like), the file's own values, and random strings.
fn xml_text(values: Vec<String>) -> impl Strategy<Value = String> + Clone {
    let numbers = proptest::collection::vec(number_text(), 0..8).prop_map(|v| v.join(" "));
    prop_oneof![
        4 => numbers,
        3 => select(values),
        1 => "\\PC{0,10}",
        1 => select(vec!["world", "true", "false", "2", "point", "pin", "fixed", "floating", "ball", " ", "0 0 0"])
            .prop_map(str::to_string),
    ]
}

/// Structure-aware edits of an XML file, written back as text.
fn xml_mutations(text: &str) -> impl Strategy<Value = String> {
    let doc = roxmltree::Document::parse(text).expect("a valid built-in XML file");
    let root = El::from(doc.root_element(), true);
    let (mut names, mut attrs, mut values) = (Vec::new(), Vec::new(), Vec::new());
    root.vocabulary(&mut names, &mut attrs, &mut values);
    names.extend(
        [
            "pamkit:contact",
            "pamkit:spring",
            "model",
            "robot",
            "sdf",
            "frame",
            "pose",
            "origin",
        ]
        .map(String::from),
    );
    attrs.extend(["relative_to", "frame", "expressed_in", "xmlns:pamkit", "version"].map(String::from));
    let name = select(names);
    let attr = select(attrs);
    let txt = xml_text(values);
    let op = prop_oneof![
        3 => any::<usize>().prop_map(XmlOp::Drop),
        2 => any::<usize>().prop_map(XmlOp::Duplicate),
        1 => (any::<usize>(), name).prop_map(|(i, s)| XmlOp::Rename(i, s)),
        5 => (any::<usize>(), any::<usize>(), txt.clone()).prop_map(|(i, k, v)| XmlOp::SetAttr(i, k, v)),
        1 => (any::<usize>(), attr, txt.clone()).prop_map(|(i, k, v)| XmlOp::AddAttr(i, k, v)),
        2 => (any::<usize>(), any::<usize>()).prop_map(|(i, k)| XmlOp::DropAttr(i, k)),
        5 => (any::<usize>(), txt).prop_map(|(i, t)| XmlOp::SetText(i, t)),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(i, j)| XmlOp::Move(i, j)),
    ];
    proptest::collection::vec(op, 1..=4).prop_map(move |ops| {
        let mut r = root.clone();
        apply(&mut r, &ops);
        let mut out = String::from("<?xml version=\"1.0\"?>\n");
        r.write(&mut out);
        out
    })
}

const XML_TOKENS: &[&str] = &[
    "<",
    ">",
    "/>",
    "</",
    "<link>",
    "</link>",
    "<joint",
    "&",
    "&amp;",
    "&#0;",
    "<!--",
    "-->",
    "<![CDATA[",
    "]]>",
    "nan",
    "1e400",
    "-",
    "\"",
    "xmlns:x=\"u\" ",
    "<!DOCTYPE x [<!ENTITY a \"b\">]>",
];

/// The description properties: no panic; an error names the file, and its line and element
/// are in the text (or it is a syntax error of text that is not XML); an accepted model holds
/// finite numbers and prepares a finite start state with the built-in actuation.
fn check(text: &str, name: &str, result: Result<Model, DescriptionError>) {
    match result {
        Err(e) => {
            let shown = message(&e);
            assert!(shown.contains(name), "error does not name the file: {shown}");
            let lines = text.lines().count().max(1) as u32;
            assert!(e.line <= lines + 1, "line {} of a {lines}-line text: {shown}", e.line);
            if e.element == "xml" {
                assert!(
                    roxmltree::Document::parse(text).is_err(),
                    "a syntax error for valid XML: {shown}"
                );
            } else {
                assert!(e.line > 0, "no line: {shown}");
                let local = e.element.rsplit(':').next().unwrap_or(&e.element);
                assert!(
                    text.contains(local),
                    "element <{}> is not in the text: {shown}",
                    e.element
                );
                if let Some(a) = &e.attribute {
                    assert!(shown.contains(a.as_str()), "{shown}");
                }
            }
        }
        Ok(m) => {
            let moving: Vec<_> = m.joints.iter().map(|j| (j.axis, j.origin, j.home)).collect();
            assert_finite("model", &(&m.links, &m.screws, &m.contacts, &moving, m.gravity));
            for j in &m.joints {
                if let Some(l) = &j.limits {
                    assert!(
                        l.lower <= l.upper && !l.effort.is_nan() && !l.velocity.is_nan(),
                        "{l:?}"
                    );
                }
            }
            let Ok(a) = parse_actuation(JUMPING_ROBOT_ACTUATION, "built-in actuation") else {
                panic!("the built-in actuation loads")
            };
            if let Ok(r) = Robot::new(m, a) {
                let joints: Vec<&str> = r.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
                if let Ok(job) = prepare(&r, &Scenario::default_jump(&joints)) {
                    assert_finite("prepared start state", &job.y0);
                }
            }
        }
    }
}

fn check_sdf(text: &str) {
    check(text, "fuzz/robot.sdf", parse_sdf(text, "fuzz/robot.sdf"));
    check(text, "fuzz/sniffed", parse_robot(text, "fuzz/sniffed"));
}

fn check_urdf(text: &str) {
    check(text, "fuzz/robot.urdf", parse_urdf(text, "fuzz/robot.urdf"));
    check(text, "fuzz/sniffed", parse_robot(text, "fuzz/sniffed"));
}

#[test]
fn the_xml_writer_round_trips_and_the_built_in_files_pass() {
    for text in [SDF, URDF] {
        let doc = roxmltree::Document::parse(text).unwrap();
        let root = El::from(doc.root_element(), true);
        let mut out = String::new();
        root.write(&mut out);
        let again = roxmltree::Document::parse(&out).unwrap();
        assert_eq!(El::from(again.root_element(), true), root);
        assert!(parse_robot(&out, "rewritten").is_ok(), "the rewritten file still loads");
        let mut dropped = root.clone();
        apply(&mut dropped, &[XmlOp::Drop(0)]);
        assert_ne!(dropped, root);
    }
    check_sdf(SDF);
    check_urdf(URDF);
    let bad = std::panic::catch_unwind(|| check("<a/>", "zz-elsewhere", parse_sdf("<a/>", "g")));
    assert!(bad.is_err(), "an error without the file name is refused");
}

#[test]
fn sdf_structured() {
    fuzz("sdf_structured", xml_mutations(SDF), 0.005, 0.05, |text| {
        check_sdf(text);
        parse_sdf(text, "x").is_ok()
    });
}

#[test]
fn sdf_raw() {
    fuzz("sdf_raw", raw_mutations(SDF, XML_TOKENS), 0.005, 0.05, |bytes| {
        check_sdf(&lossy(bytes));
        parse_sdf(&lossy(bytes), "x").is_ok()
    });
}

#[test]
fn urdf_structured() {
    fuzz("urdf_structured", xml_mutations(URDF), 0.005, 0.05, |text| {
        check_urdf(text);
        parse_urdf(text, "x").is_ok()
    });
}

#[test]
fn urdf_raw() {
    fuzz("urdf_raw", raw_mutations(URDF, XML_TOKENS), 0.005, 0.05, |bytes| {
        check_urdf(&lossy(bytes));
        parse_urdf(&lossy(bytes), "x").is_ok()
    });
}
