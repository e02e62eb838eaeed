//! Robot descriptions: SDF 1.6 and URDF readers for the subset robots use, with a
//! `pamkit:contact` extension for ground contacts.

pub mod actuation;
pub mod scenario;
mod sdf;
mod urdf;
mod xml;

#[cfg(test)]
mod tests;

use crate::multibody::Model;
use xml::Src;

/// Why a description could not be read: where (file, line, element, attribute) and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", location(.source_name, *.line, .element, .attribute))]
pub struct DescriptionError {
    /// File name or other label of the text.
    pub source_name: String,
    /// 1-based line of the offending element or attribute (0 when the file could not be read).
    pub line: u32,
    /// Element name, e.g. `mass` or `pamkit:contact`.
    pub element: String,
    /// Attribute name, when the problem is in an attribute.
    pub attribute: Option<String>,
    /// What is wrong and what was expected.
    pub message: String,
}

/// ` attribute "x"` for the error display, or nothing.
fn attr_suffix(a: &Option<String>) -> String {
    a.as_ref().map_or(String::new(), |a| format!(" attribute \"{a}\""))
}

/// Parse XML, mapping syntax errors to a located error.
fn document<'i>(text: &'i str, source_name: &str) -> Result<roxmltree::Document<'i>, DescriptionError> {
    roxmltree::Document::parse(text).map_err(|e| DescriptionError {
        source_name: source_name.to_string(),
        line: e.pos().row,
        element: "xml".into(),
        attribute: None,
        message: format!("malformed XML: {e}"),
    })
}

/// Read the root element as `expected` ("sdf" or "robot"), or sniff it when None.
fn parse_as(text: &str, source_name: &str, expected: Option<&str>) -> Result<Model, DescriptionError> {
    let doc = document(text, source_name)?;
    let src = Src { name: source_name };
    let root = doc.root_element();
    match (root.tag_name().name(), expected) {
        ("sdf", None | Some("sdf")) => sdf::read(src, root),
        ("robot", None | Some("robot")) => urdf::read(src, root),
        (found, want) => {
            let want = want.map_or("<sdf> (SDF) or <robot> (URDF)".to_string(), |w| format!("<{w}>"));
            Err(src.err(
                root,
                None,
                format!("unexpected root element <{found}>: expected {want}"),
            ))
        }
    }
}

/// Read an SDF 1.6 description (first `<model>`).
pub fn parse_sdf(text: &str, source_name: &str) -> Result<Model, DescriptionError> {
    parse_as(text, source_name, Some("sdf"))
}

/// Read a URDF description.
pub fn parse_urdf(text: &str, source_name: &str) -> Result<Model, DescriptionError> {
    parse_as(text, source_name, Some("robot"))
}

/// Sniffs the root element (`<sdf>` or `<robot>`) and reads either format.
pub fn parse_robot(text: &str, source_name: &str) -> Result<Model, DescriptionError> {
    parse_as(text, source_name, None)
}

/// Reads the file (error names the path), then [`parse_robot`].
pub fn load_robot_file(path: &std::path::Path) -> Result<Model, DescriptionError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| DescriptionError {
        source_name: name.clone(),
        line: 0,
        element: "file".into(),
        attribute: None,
        message: format!("cannot read the file: {e}"),
    })?;
    parse_robot(&text, &name)
}

/// `file:line: <element> attribute "x": `, or just `file: ` when the file could not be read.
fn location(source: &str, line: u32, element: &str, attribute: &Option<String>) -> String {
    if line == 0 {
        format!("{source}: ")
    } else {
        format!("{source}:{line}: <{element}>{}: ", attr_suffix(attribute))
    }
}
