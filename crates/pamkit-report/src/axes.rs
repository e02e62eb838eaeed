//! Axes shared by the figures: data-to-pixel maps, tick sets, margins, frame, grid and labels.

use crate::svg::{Anchor, Svg, Text, esc, num};
use crate::ticks::{fmt_linear, fmt_log, log_ticks, nice_ticks_step, pad_degenerate, pow10};

/// Axis scale.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scale {
    /// Linear axis.
    #[default]
    Linear,
    /// Base-10 logarithmic axis (non-positive values are skipped).
    Log10,
}

pub(crate) const TICK_FONT: f64 = 12.0;
pub(crate) const LABEL_FONT: f64 = 14.0;
pub(crate) const TITLE_FONT: f64 = 16.0;
pub(crate) const TICK_LEN: f64 = 5.0;
pub(crate) const MINOR_LEN: f64 = 3.0;
/// Space between a tick end and its label.
pub(crate) const TICK_GAP: f64 = 4.0;
pub(crate) const FRAME_COLOUR: &str = "#222222";
pub(crate) const GRID_COLOUR: &str = "#e3e3e3";
pub(crate) const MINOR_GRID_COLOUR: &str = "#f1f1f1";

/// The axis coordinate of a data value: the value itself, or `log10` of it on a log axis. `None`
/// when the value cannot be shown (not finite, or not positive on a log axis).
pub(crate) fn to_axis(v: f64, scale: Scale) -> Option<f64> {
    if !v.is_finite() {
        return None;
    }
    match scale {
        Scale::Linear => Some(v),
        Scale::Log10 => (v > 0.0).then(|| v.log10()),
    }
}

/// Data value of an axis coordinate (inverse of [`to_axis`]).
pub(crate) fn from_axis(t: f64, scale: Scale) -> f64 {
    match scale {
        Scale::Linear => t,
        Scale::Log10 => 10f64.powf(t),
    }
}

/// Maps data values on one axis to pixels: `lo` goes to `px_lo` and `hi` to `px_hi`, linearly in
/// the value (linear scale) or in its logarithm (log scale). For a y axis `px_lo` is the bottom
/// pixel row, which is larger than `px_hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisMap {
    /// Data value at `px_lo`.
    pub lo: f64,
    /// Data value at `px_hi`.
    pub hi: f64,
    /// Whether values are placed linearly or by their logarithm.
    pub scale: Scale,
    /// Pixel of `lo`.
    pub px_lo: f64,
    /// Pixel of `hi`.
    pub px_hi: f64,
}

impl AxisMap {
    /// The map taking `lo` to `px_lo` and `hi` to `px_hi` on a `scale` axis.
    pub fn new(lo: f64, hi: f64, scale: Scale, px_lo: f64, px_hi: f64) -> Self {
        Self {
            lo,
            hi,
            scale,
            px_lo,
            px_hi,
        }
    }

    /// Pixel of a data value; `None` if the value cannot be shown on this axis.
    pub fn map(&self, v: f64) -> Option<f64> {
        let p = self.map_axis(to_axis(v, self.scale)?);
        p.is_finite().then_some(p)
    }

    /// Pixel of an axis coordinate (`log10` of the value on a log axis).
    pub fn map_axis(&self, t: f64) -> f64 {
        let a = to_axis(self.lo, self.scale).unwrap_or(0.0);
        let b = to_axis(self.hi, self.scale).unwrap_or(1.0);
        let d = if b != a { b - a } else { 1.0 };
        self.px_lo + (t - a) / d * (self.px_hi - self.px_lo)
    }
}

/// The ticks of one axis: labelled major ticks and unlabelled minor ones, in data units.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Ticks {
    pub major: Vec<(f64, String)>,
    pub minor: Vec<f64>,
}

/// The shown range and the ticks of an axis. `range` is the data extent (`None`: no data, a
/// default range is used). With `snap`, a linear range is widened to the enclosing ticks and a log
/// range to whole decades when that adds little (a log range is else padded by 3 %); otherwise the
/// range is used as given with the ticks inside it.
pub(crate) fn axis_setup(range: Option<(f64, f64)>, scale: Scale, snap: bool) -> ((f64, f64), Ticks) {
    match scale {
        Scale::Linear => {
            let (lo, hi) = pad_degenerate(range.map_or(0.0, |r| r.0), range.map_or(1.0, |r| r.1));
            // Snap to the enclosing ticks only when that widens the range by at most 15 %.
            let covering = nice_ticks_step(lo, hi, 6, true)
                .filter(|lt| snap && lt.values.len() >= 2)
                .filter(|lt| lt.values[lt.values.len() - 1] - lt.values[0] <= 1.15 * (hi - lo));
            let (lo, hi, lt) = match covering {
                Some(lt) => (lt.values[0], lt.values[lt.values.len() - 1], lt),
                None => match nice_ticks_step(lo, hi, 6, false) {
                    Some(lt) => (lo, hi, lt),
                    None => return ((lo, hi), Ticks::default()),
                },
            };
            let tol = (hi - lo) * 1e-9;
            let vals: Vec<f64> = lt
                .values
                .iter()
                .copied()
                .filter(|&v| v >= lo - tol && v <= hi + tol)
                .collect();
            let max_abs = vals.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let major = vals
                .iter()
                .map(|&v| (v, fmt_linear(v, lt.step, lt.exp, max_abs)))
                .collect();
            (
                (lo, hi),
                Ticks {
                    major,
                    minor: Vec::new(),
                },
            )
        }
        Scale::Log10 => {
            let (mut lo, mut hi) = match range {
                Some((a, b)) if a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite() => (a.min(b), a.max(b)),
                _ => (1.0, 10.0),
            };
            if hi / lo < 1.0 + 1e-9 {
                lo /= 2.0;
                hi *= 2.0;
            }
            if snap {
                let (l0, l1) = (lo.log10(), hi.log10());
                let (s0, s1) = ((l0 + 1e-9).floor(), (l1 - 1e-9).ceil());
                if s1 > s0 && s1 - s0 <= 1.25 * (l1 - l0) {
                    lo = pow10(s0 as i32);
                    hi = pow10(s1 as i32);
                } else {
                    let pad = (0.03 * (l1 - l0)).max(0.01);
                    lo = 10f64.powf(l0 - pad);
                    hi = 10f64.powf(l1 + pad);
                }
            }
            ((lo, hi), log_axis_ticks(lo, hi))
        }
    }
}

/// Ticks of a log axis over `[lo, hi]`: decades labelled (thinned to at most ~7 labels on wide
/// ranges), 2..9 multiples as minor ticks; on ranges too narrow for two decades the 1-2-5 multiples
/// (or all 1..9 multiples, or linear 1-2-5 ticks) are labelled instead.
pub(crate) fn log_axis_ticks(lo: f64, hi: f64) -> Ticks {
    let (major, minor) = log_ticks(lo, hi);
    if major.len() >= 2 {
        if major.len() <= 8 {
            return Ticks {
                major: major.iter().map(|&v| (v, fmt_log(v))).collect(),
                minor,
            };
        }
        let stride = major.len().div_ceil(6) as i32;
        let (mut keep, mut rest) = (Vec::new(), Vec::new());
        for &v in &major {
            let k = v.log10().round() as i32;
            if k.rem_euclid(stride) == 0 {
                keep.push((v, fmt_log(v)))
            } else {
                rest.push(v)
            }
        }
        return Ticks {
            major: keep,
            minor: rest,
        };
    }
    let mut all: Vec<f64> = major.iter().chain(minor.iter()).copied().collect();
    all.sort_by(f64::total_cmp);
    let mantissa = |v: f64| {
        let k = (v.log10() + 1e-9).floor() as i32;
        (v / pow10(k)).round() as i32
    };
    let (one25, others): (Vec<f64>, Vec<f64>) = all.iter().partition(|&&v| matches!(mantissa(v), 1 | 2 | 5));
    if one25.len() >= 2 {
        return Ticks {
            major: one25.iter().map(|&v| (v, fmt_log(v))).collect(),
            minor: others,
        };
    }
    if all.len() >= 2 {
        return Ticks {
            major: all.iter().map(|&v| (v, fmt_log(v))).collect(),
            minor: Vec::new(),
        };
    }
    // Less than one multiple apart: linear ticks inside the range.
    let Some(lt) = nice_ticks_step(lo, hi, 4, false) else {
        return Ticks::default();
    };
    let vals: Vec<f64> = lt
        .values
        .iter()
        .copied()
        .filter(|&v| v >= lo && v <= hi && v > 0.0)
        .collect();
    let max_abs = vals.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Ticks {
        major: vals
            .iter()
            .map(|&v| (v, fmt_linear(v, lt.step, lt.exp, max_abs)))
            .collect(),
        minor: Vec::new(),
    }
}

/// What [`Frame::layout`] needs to place the plot rectangle.
pub(crate) struct FrameSpec<'a> {
    pub width: f64,
    pub height: f64,
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_range: (f64, f64),
    pub x_scale: Scale,
    pub x_ticks: Ticks,
    pub y_range: (f64, f64),
    pub y_scale: Scale,
    pub y_ticks: Ticks,
    /// Room kept right of the plot (legend outside, colour bar).
    pub extra_right: f64,
}

/// The plot rectangle `[x0, x1] x [y0, y1]` (pixels, `y0` at the top) with its axes.
#[derive(Clone, Debug)]
pub(crate) struct Frame {
    pub width: f64,
    pub height: f64,
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
    pub xmap: AxisMap,
    pub ymap: AxisMap,
    pub x_ticks: Ticks,
    pub y_ticks: Ticks,
}

/// Font size at most `size` at which `s` fits in `avail` pixels (not below 8).
pub(crate) fn fit_font(s: &str, avail: f64, size: f64) -> f64 {
    let w = Text::new(size).width(s);
    if w <= avail || w <= 0.0 {
        size
    } else {
        (size * avail / w).max(8.0)
    }
}

impl Frame {
    /// Margins sized so that tick labels, axis labels and the title never overlap the plot.
    pub fn layout(spec: FrameSpec<'_>) -> Frame {
        let tick_text = Text::new(TICK_FONT);
        let ytw = spec
            .y_ticks
            .major
            .iter()
            .map(|(_, s)| tick_text.width(s))
            .fold(0.0, f64::max);
        let first_xw = spec.x_ticks.major.first().map_or(0.0, |(_, s)| tick_text.width(s));
        let last_xw = spec.x_ticks.major.last().map_or(0.0, |(_, s)| tick_text.width(s));
        let y_label_room = if spec.y_label.is_empty() {
            0.0
        } else {
            LABEL_FONT + 10.0
        };
        let mut left = (10.0 + y_label_room + ytw + TICK_LEN + TICK_GAP).max(0.5 * first_xw + 8.0);
        let mut right = (0.5 * last_xw + 8.0).max(18.0) + spec.extra_right;
        let mut top = if spec.title.is_empty() {
            14.0
        } else {
            18.0 + TITLE_FONT + 12.0
        };
        let x_label_room = if spec.x_label.is_empty() { 0.0 } else { 8.0 + LABEL_FONT };
        let mut bottom = TICK_LEN + TICK_GAP + TICK_FONT + x_label_room + 12.0;
        // Tiny images: give the plot at least 40 % of each dimension.
        let shrink = |a: &mut f64, b: &mut f64, total: f64| {
            let max = 0.6 * total;
            if *a + *b > max {
                let f = max / (*a + *b);
                *a *= f;
                *b *= f;
            }
        };
        shrink(&mut left, &mut right, spec.width);
        shrink(&mut top, &mut bottom, spec.height);
        let (x0, x1) = (left.round(), (spec.width - right).round());
        let (y0, y1) = (top.round(), (spec.height - bottom).round());
        Frame {
            width: spec.width,
            height: spec.height,
            x0,
            x1,
            y0,
            y1,
            xmap: AxisMap::new(spec.x_range.0, spec.x_range.1, spec.x_scale, x0, x1),
            ymap: AxisMap::new(spec.y_range.0, spec.y_range.1, spec.y_scale, y1, y0),
            x_ticks: spec.x_ticks,
            y_ticks: spec.y_ticks,
        }
    }

    pub fn inside(&self, x: f64, y: f64, tol: f64) -> bool {
        x >= self.x0 - tol && x <= self.x1 + tol && y >= self.y0 - tol && y <= self.y1 + tol
    }

    /// Pixel positions of ticks that fall inside the frame.
    fn x_px(&self, v: f64) -> Option<f64> {
        self.xmap.map(v).filter(|p| *p >= self.x0 - 0.5 && *p <= self.x1 + 0.5)
    }
    fn y_px(&self, v: f64) -> Option<f64> {
        self.ymap.map(v).filter(|p| *p >= self.y0 - 0.5 && *p <= self.y1 + 0.5)
    }

    /// Light grid lines at the major ticks (and fainter ones at minor ticks of log axes).
    pub fn draw_grid(&self, svg: &mut Svg) {
        let mut minor = String::new();
        let mut major = String::new();
        for &v in &self.x_ticks.minor {
            if let Some(p) = self.x_px(v) {
                minor.push_str(&format!("M{} {}V{}", num(p), num(self.y0), num(self.y1)));
            }
        }
        for &v in &self.y_ticks.minor {
            if let Some(p) = self.y_px(v) {
                minor.push_str(&format!("M{} {}H{}", num(self.x0), num(p), num(self.x1)));
            }
        }
        for (v, _) in &self.x_ticks.major {
            if let Some(p) = self.x_px(*v) {
                major.push_str(&format!("M{} {}V{}", num(p), num(self.y0), num(self.y1)));
            }
        }
        for (v, _) in &self.y_ticks.major {
            if let Some(p) = self.y_px(*v) {
                major.push_str(&format!("M{} {}H{}", num(self.x0), num(p), num(self.x1)));
            }
        }
        svg.path(
            &minor,
            &format!(r#"fill="none" stroke="{MINOR_GRID_COLOUR}" stroke-width="1""#),
        );
        svg.path(
            &major,
            &format!(r#"fill="none" stroke="{GRID_COLOUR}" stroke-width="1""#),
        );
    }

    /// Frame box, outward ticks, tick labels and axis labels.
    pub fn draw_axes(&self, svg: &mut Svg, x_label: &str, y_label: &str) {
        let mut ticks = String::new();
        let mut minor = String::new();
        let xs: Vec<(f64, &str)> = self
            .x_ticks
            .major
            .iter()
            .filter_map(|(v, s)| self.x_px(*v).map(|p| (p, s.as_str())))
            .collect();
        let ys: Vec<(f64, &str)> = self
            .y_ticks
            .major
            .iter()
            .filter_map(|(v, s)| self.y_px(*v).map(|p| (p, s.as_str())))
            .collect();
        for &(p, _) in &xs {
            ticks.push_str(&format!("M{} {}v{}", num(p), num(self.y1), num(TICK_LEN)));
        }
        for &(p, _) in &ys {
            ticks.push_str(&format!("M{} {}h{}", num(self.x0), num(p), num(-TICK_LEN)));
        }
        for &v in &self.x_ticks.minor {
            if let Some(p) = self.x_px(v) {
                minor.push_str(&format!("M{} {}v{}", num(p), num(self.y1), num(MINOR_LEN)));
            }
        }
        for &v in &self.y_ticks.minor {
            if let Some(p) = self.y_px(v) {
                minor.push_str(&format!("M{} {}h{}", num(self.x0), num(p), num(-MINOR_LEN)));
            }
        }
        svg.path(
            &minor,
            &format!(r#"fill="none" stroke="{FRAME_COLOUR}" stroke-width="0.8""#),
        );
        svg.path(
            &ticks,
            &format!(r#"fill="none" stroke="{FRAME_COLOUR}" stroke-width="1""#),
        );
        svg.rect(
            self.x0,
            self.y0,
            self.x1 - self.x0,
            self.y1 - self.y0,
            &format!(r#"fill="none" stroke="{FRAME_COLOUR}" stroke-width="1""#),
        );

        // x tick labels, every n-th one if they would touch.
        let tt = Text::new(TICK_FONT).anchor(Anchor::Middle);
        let maxw = xs.iter().map(|(_, s)| tt.width(s)).fold(0.0, f64::max);
        let spacing = xs
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).abs())
            .fold(f64::INFINITY, f64::min);
        let stride = if spacing.is_finite() && spacing > 0.0 {
            ((maxw + 10.0) / spacing).ceil().max(1.0)
        } else {
            1.0
        };
        let stride = stride as usize;
        // Keep the label of zero (or the first) and every stride-th from it.
        let anchor_i = xs.iter().position(|(_, s)| *s == "0").unwrap_or(0);
        let x_label_y = self.y1 + TICK_LEN + TICK_GAP + 0.8 * TICK_FONT;
        for (i, &(p, s)) in xs.iter().enumerate() {
            if i.abs_diff(anchor_i) % stride == 0 {
                svg.text(p, x_label_y, s, &tt);
            }
        }
        let ty = Text::new(TICK_FONT).anchor(Anchor::End).centred();
        for &(p, s) in &ys {
            svg.text(self.x0 - TICK_LEN - TICK_GAP, p, s, &ty);
        }

        if !x_label.is_empty() {
            let size = fit_font(x_label, self.x1 - self.x0, LABEL_FONT);
            let t = Text::new(size).anchor(Anchor::Middle);
            let y = x_label_y + 0.25 * TICK_FONT + 8.0 + 0.8 * size;
            svg.text(0.5 * (self.x0 + self.x1), y, x_label, &t);
        }
        if !y_label.is_empty() {
            let size = fit_font(y_label, self.y1 - self.y0, LABEL_FONT);
            let t = Text::new(size).anchor(Anchor::Middle).rotate(-90.0).centred();
            svg.text(10.0 + 0.5 * LABEL_FONT, 0.5 * (self.y0 + self.y1), y_label, &t);
        }
    }

    /// The title, centred over the plot (over the whole figure if it is wider than the plot).
    pub fn draw_title(&self, svg: &mut Svg, title: &str) {
        if title.is_empty() {
            return;
        }
        let size = fit_font(title, self.width - 20.0, TITLE_FONT);
        let t = Text::new(size).anchor(Anchor::Middle).bold().fill("#111111");
        let w = t.width(title);
        let mut cx = 0.5 * (self.x0 + self.x1);
        if cx - 0.5 * w < 10.0 || cx + 0.5 * w > self.width - 10.0 {
            cx = 0.5 * self.width;
        }
        svg.text(cx, 18.0 + 0.8 * size, title, &t);
    }

    /// A "no data" note in the middle of the plot.
    pub fn draw_no_data(&self, svg: &mut Svg) {
        let t = Text::new(LABEL_FONT)
            .anchor(Anchor::Middle)
            .centred()
            .italic()
            .fill("#777777");
        svg.text(0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1), "no data", &t);
    }
}

/// A small `<title>`-free comment so a reader of the SVG source sees what made it.
pub(crate) fn generator_comment(svg: &mut Svg, what: &str) {
    svg.raw(&format!("<!-- pamkit {} -->\n", esc(what).replace("--", "- -")));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_to_pixel_linear_and_log() {
        let m = AxisMap::new(0.0, 10.0, Scale::Linear, 100.0, 500.0);
        assert_eq!(m.map(0.0), Some(100.0));
        assert_eq!(m.map(2.5), Some(200.0));
        assert_eq!(m.map(10.0), Some(500.0));
        assert_eq!(m.map(f64::NAN), None);
        // y axes run upwards: lo at the bottom pixel
        let y = AxisMap::new(0.0, 1.0, Scale::Linear, 400.0, 50.0);
        assert_eq!(y.map(0.25), Some(312.5));
        let l = AxisMap::new(10.0, 1000.0, Scale::Log10, 0.0, 200.0);
        assert!((l.map(100.0).unwrap() - 100.0).abs() < 1e-9);
        assert!((l.map(10f64.powf(2.5)).unwrap() - 150.0).abs() < 1e-9);
        assert_eq!(l.map(0.0), None);
        assert_eq!(l.map(-5.0), None);
    }

    #[test]
    fn axis_setup_snaps_and_pads() {
        let ((lo, hi), t) = axis_setup(Some((0.0, 0.97)), Scale::Linear, true);
        assert_eq!((lo, hi), (0.0, 1.0));
        assert_eq!(t.major.first().unwrap().1, "0");
        assert_eq!(t.major.last().unwrap().1, "1.0");
        // snapping would add a third: the data range is kept, with the ticks inside
        let ((lo, hi), t) = axis_setup(Some((-45.0, 45.0)), Scale::Linear, true);
        assert_eq!((lo, hi), (-45.0, 45.0));
        let labels: Vec<&str> = t.major.iter().map(|(_, s)| s.as_str()).collect();
        assert_eq!(labels, ["\u{2212}40", "\u{2212}20", "0", "20", "40"]);
        // degenerate: all equal values get a range around them
        let ((lo, hi), t) = axis_setup(Some((5.0, 5.0)), Scale::Linear, true);
        assert!(lo < 5.0 && hi > 5.0 && t.major.len() >= 4);
        // log: close to whole decades snaps, [3, 20000] does not
        let ((lo, hi), _) = axis_setup(Some((1.2, 950.0)), Scale::Log10, true);
        assert_eq!((lo, hi), (1.0, 1000.0));
        let ((lo, hi), t) = axis_setup(Some((3.0, 20000.0)), Scale::Log10, true);
        assert!(lo < 3.0 && lo > 2.0 && hi > 20000.0 && hi < 30000.0);
        let labels: Vec<&str> = t.major.iter().map(|(_, s)| s.as_str()).collect();
        assert_eq!(labels, ["10", "100", "1000", "10000"]);
        // narrow log range: 1-2-5 labels
        let (_, t) = axis_setup(Some((1.5, 6.0)), Scale::Log10, false);
        let labels: Vec<&str> = t.major.iter().map(|(_, s)| s.as_str()).collect();
        assert_eq!(labels, ["2", "5"]);
        // very wide log range: thinned
        let (_, t) = axis_setup(Some((1e-6, 1e12)), Scale::Log10, false);
        assert!(t.major.len() <= 7 && t.major.len() >= 3, "{:?}", t.major);
    }
}
