//! One of the thesis' ch. 6 findings set beside what the model finds.

/// A thesis finding and ours.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// Study name (`stiffness`, `timing`, `pulley`, `cam`, `muscle-length`, `combined`, `knee-exo`).
    pub study: &'static str,
    /// What is compared.
    pub finding: &'static str,
    /// The thesis' result, as it states it (with its figure or table).
    pub thesis: String,
    /// Ours, in the same terms.
    pub ours: String,
    /// Our headline number (the one the verdict tests), where there is one.
    pub value: Option<f64>,
    /// Whether ours agrees with the thesis within the finding's stated margin.
    pub agrees: bool,
}

impl Finding {
    /// `agrees` / `differs`.
    pub fn verdict(&self) -> &'static str {
        if self.agrees { "agrees" } else { "differs" }
    }
}

/// Format an optional number with `digits` decimals, or "none".
pub(crate) fn fmt_opt(x: Option<f64>, digits: usize) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v:.digits$}"),
        _ => "none".into(),
    }
}
