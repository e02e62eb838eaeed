//! A minimal SVG writer: XML escaping, compact numbers, text with width estimates.

use std::fmt::Write;

/// Escapes text for XML content and attribute values; drops control characters XML forbids and
/// turns line breaks into spaces (SVG text is one line).
pub(crate) fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\n' | '\r' | '\t' => o.push(' '),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => {}
            c => o.push(c),
        }
    }
    o
}

/// A coordinate with at most two decimals and no trailing zeros (non-finite becomes 0).
pub(crate) fn num(v: f64) -> String {
    if !v.is_finite() {
        return "0".to_string();
    }
    let mut s = format!("{v:.2}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".to_string();
    }
    s
}

/// Estimated advance width of `s` in pixels at font size `size`. The per-glyph widths are those of
/// DejaVu Sans (the widest common default sans-serif), so on other fonts the estimate is generous.
pub(crate) fn text_width(s: &str, size: f64) -> f64 {
    let em: f64 = s
        .chars()
        .map(|c| match c {
            ' ' | '.' | ',' | '\'' | '|' | '!' | ':' | ';' => 0.32,
            'i' | 'j' | 'l' | 'I' => 0.29,
            'f' | 't' | '(' | ')' | '[' | ']' | '/' | '\\' | '-' => 0.39,
            'r' => 0.42,
            '0'..='9' => 0.64,
            'm' => 0.98,
            'w' => 0.82,
            'M' | 'W' | '%' => 0.96,
            '\u{2212}' | '+' | '=' | '<' | '>' | '\u{00d7}' | '~' => 0.84,
            'A'..='Z' => 0.72,
            'a'..='z' => 0.61,
            '\u{0370}'..='\u{03ff}' => 0.64,
            _ => 0.7,
        })
        .sum();
    em * size
}

/// Horizontal anchor of a text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Anchor {
    Start,
    Middle,
    End,
}

/// Text appearance. The anchor point is `(x, y)` of [`Svg::text`]; `dy` moves the baseline down
/// (before rotation, so `dy = 0.35 * size` centres the text vertically on the anchor), and
/// `rotate` turns the text about the anchor point (degrees, clockwise on screen).
#[derive(Clone, Debug)]
pub(crate) struct Text {
    pub size: f64,
    pub anchor: Anchor,
    pub bold: bool,
    pub italic: bool,
    pub rotate: f64,
    pub dy: f64,
    pub fill: String,
    pub halo: Option<String>,
}

impl Text {
    pub fn new(size: f64) -> Self {
        Self {
            size,
            anchor: Anchor::Start,
            bold: false,
            italic: false,
            rotate: 0.0,
            dy: 0.0,
            fill: "#222222".to_string(),
            halo: None,
        }
    }
    pub fn anchor(mut self, a: Anchor) -> Self {
        self.anchor = a;
        self
    }
    pub fn bold(mut self) -> Self {
        self.bold = true;
        self
    }
    pub fn italic(mut self) -> Self {
        self.italic = true;
        self
    }
    pub fn rotate(mut self, deg: f64) -> Self {
        self.rotate = deg;
        self
    }
    /// Baseline shifted so the text is centred vertically on the anchor.
    pub fn centred(mut self) -> Self {
        self.dy = 0.35 * self.size;
        self
    }
    pub fn fill(mut self, c: &str) -> Self {
        self.fill = c.to_string();
        self
    }
    pub fn halo(mut self, c: &str) -> Self {
        self.halo = Some(c.to_string());
        self
    }
    /// Estimated width of `s` in this style.
    pub fn width(&self, s: &str) -> f64 {
        text_width(s, self.size) * if self.bold { 1.08 } else { 1.0 }
    }
}

/// An SVG document being written.
pub(crate) struct Svg {
    out: String,
}

impl Svg {
    /// Starts a `w` x `h` pixel document on a white background.
    pub fn new(w: f64, h: f64) -> Self {
        let mut out = String::with_capacity(16 * 1024);
        let _ = writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif">"#,
            w = num(w),
            h = num(h)
        );
        let _ = writeln!(
            out,
            r##"<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##,
            num(w),
            num(h)
        );
        Self { out }
    }

    /// Appends raw SVG markup (already escaped).
    pub fn raw(&mut self, s: &str) {
        self.out.push_str(s);
    }

    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, attrs: &str) {
        let _ = writeln!(
            self.out,
            r#"<rect x="{}" y="{}" width="{}" height="{}" {attrs}/>"#,
            num(x),
            num(y),
            num(w.max(0.0)),
            num(h.max(0.0))
        );
    }

    pub fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, attrs: &str) {
        let _ = writeln!(
            self.out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" {attrs}/>"#,
            num(x1),
            num(y1),
            num(x2),
            num(y2)
        );
    }

    pub fn polyline(&mut self, pts: &[(f64, f64)], attrs: &str) {
        if pts.len() < 2 {
            return;
        }
        let mut p = String::with_capacity(pts.len() * 14);
        for (i, &(x, y)) in pts.iter().enumerate() {
            if i > 0 {
                p.push(' ');
            }
            p.push_str(&num(x));
            p.push(',');
            p.push_str(&num(y));
        }
        let _ = writeln!(self.out, r#"<polyline points="{p}" fill="none" {attrs}/>"#);
    }

    pub fn path(&mut self, d: &str, attrs: &str) {
        if d.is_empty() {
            return;
        }
        let _ = writeln!(self.out, r#"<path d="{d}" {attrs}/>"#);
    }

    /// Writes `s` (unescaped text) at anchor `(x, y)`.
    pub fn text(&mut self, x: f64, y: f64, s: &str, t: &Text) {
        if s.is_empty() {
            return;
        }
        let mut a = String::new();
        let _ = write!(a, r#"x="{}" y="{}" font-size="{}""#, num(x), num(y + t.dy), num(t.size));
        match t.anchor {
            Anchor::Start => {}
            Anchor::Middle => a.push_str(r#" text-anchor="middle""#),
            Anchor::End => a.push_str(r#" text-anchor="end""#),
        }
        if t.bold {
            a.push_str(r#" font-weight="bold""#);
        }
        if t.italic {
            a.push_str(r#" font-style="italic""#);
        }
        let _ = write!(a, r#" fill="{}""#, esc(&t.fill));
        if let Some(h) = &t.halo {
            let _ = write!(
                a,
                r#" stroke="{}" stroke-width="3" stroke-linejoin="round" paint-order="stroke""#,
                esc(h)
            );
        }
        if t.rotate != 0.0 {
            let _ = write!(a, r#" transform="rotate({} {} {})""#, num(t.rotate), num(x), num(y));
        }
        let _ = writeln!(self.out, "<text {a}>{}</text>", esc(s));
    }

    /// Closes the document.
    pub fn finish(mut self) -> String {
        self.out.push_str("</svg>\n");
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_and_numbers() {
        assert_eq!(esc(r#"a<b & "c">'d'"#), "a&lt;b &amp; &quot;c&quot;&gt;&apos;d&apos;");
        assert_eq!(esc("x\u{1}y\nz"), "xy z");
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.2345), "1.23");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(10.50), "10.5");
        assert_eq!(num(f64::NAN), "0");
    }

    #[test]
    fn widths_grow_with_text() {
        assert!(text_width("1000", 12.0) > text_width("10", 12.0));
        assert!(text_width("Force F (N)", 14.0) > 60.0);
    }
}
