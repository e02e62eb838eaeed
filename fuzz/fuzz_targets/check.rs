//! The checks every target makes (the same properties as `crates/pamkit/tests/fuzz_*.rs`).

#![allow(dead_code)]

use pamkit::units::Dimension;

/// Every dimension a quantity string may be read as.
pub const DIMENSIONS: [Dimension; 18] = [
    Dimension::Length,
    Dimension::Pressure,
    Dimension::Mass,
    Dimension::Time,
    Dimension::Angle,
    Dimension::Stiffness,
    Dimension::TorsionalStiffness,
    Dimension::Volume,
    Dimension::Slope,
    Dimension::Force,
    Dimension::Torque,
    Dimension::MassFlow,
    Dimension::Damping,
    Dimension::Temperature,
    Dimension::Viscosity,
    Dimension::GasConstant,
    Dimension::Voltage,
    Dimension::Dimensionless,
];

/// The error's message (with its `source()` chain) names the file.
pub fn names(e: &dyn std::error::Error, file: &str) {
    let mut shown = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        shown.push_str(&format!(" | {c}"));
        cur = c.source();
    }
    assert!(shown.contains(file), "the error does not name {file}: {shown}");
}

/// The value's `Debug` rendering holds no NaN or infinity outside its quoted strings.
pub fn finite(value: &impl std::fmt::Debug) {
    let debug = format!("{value:?}");
    let mut plain = String::new();
    let mut chars = debug.chars();
    while let Some(c) = chars.next() {
        if c == '"' {
            while let Some(d) = chars.next() {
                match d {
                    '\\' => {
                        chars.next();
                    }
                    '"' => break,
                    _ => {}
                }
            }
            plain.push(' ');
        } else {
            plain.push(c);
        }
    }
    let bad = plain
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '.' || c == '-'))
        .any(|t| matches!(t.trim_start_matches('-'), "NaN" | "inf"));
    assert!(!bad, "accepted with a non-finite number: {debug}");
}
