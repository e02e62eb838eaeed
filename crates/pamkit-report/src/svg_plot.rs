//! Line plots: several series on linear or log axes, legend, reference lines, annotated points.

use crate::axes::{AxisMap, Frame, FrameSpec, axis_setup, generator_comment, to_axis};
use crate::svg::{Anchor, Svg, Text, num};
use crate::ticks::pad_degenerate;
use crate::{LineStyle, Marker, Scale, Series};

/// Okabe–Ito colours (colour-blind safe), in the order series get them; yellow last (weak on white).
pub(crate) const PALETTE: [&str; 8] = [
    "#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#000000", "#F0E442",
];

/// Where the legend goes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LegendPos {
    /// Inside the plot, top right corner.
    #[default]
    TopRight,
    /// Inside the plot, top left corner.
    TopLeft,
    /// Inside the plot, bottom right corner.
    BottomRight,
    /// Inside the plot, bottom left corner.
    BottomLeft,
    /// The inside corner that covers the least of the data.
    Best,
    /// Right of the plot, outside the frame.
    OutsideRight,
    /// No legend.
    Hidden,
}

/// A line plot; build it with [`LinePlot::new`] and the chained setters, then call
/// [`LinePlot::to_svg`].
#[derive(Clone, Debug, PartialEq)]
pub struct LinePlot {
    /// Title above the plot.
    pub title: String,
    /// Label of the x axis (the quantity and its unit).
    pub x_label: String,
    /// Label of the y axis (the quantity and its unit).
    pub y_label: String,
    /// The curves, drawn in this order in the colours of the palette.
    pub series: Vec<Series>,
    /// Scale of the x axis.
    pub x_scale: Scale,
    /// Scale of the y axis.
    pub y_scale: Scale,
    /// Shown x range; `None`: the data range widened to the enclosing ticks.
    pub x_range: Option<(f64, f64)>,
    /// Shown y range; `None`: the data range widened to the enclosing ticks.
    pub y_range: Option<(f64, f64)>,
    /// Vertical reference lines with labels, e.g. the valve close time.
    pub vlines: Vec<(f64, String)>,
    /// Annotated points.
    pub markers: Vec<Marker>,
    /// Figure width in pixels.
    pub width: u32,
    /// Figure height in pixels.
    pub height: u32,
    /// Legend placement (only series with a non-empty label are listed).
    pub legend: LegendPos,
}

/// Legend geometry.
const LEGEND_FONT: f64 = 12.0;
const LEGEND_ROW: f64 = 18.0;
const LEGEND_SAMPLE: f64 = 28.0;
const LEGEND_PAD: f64 = 8.0;
const LINE_WIDTH: f64 = 1.8;
const MARKER_R: f64 = 3.2;

impl LinePlot {
    /// An empty 720 x 480 plot with linear axes and the legend top right.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            series: Vec::new(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            x_range: None,
            y_range: None,
            vlines: Vec::new(),
            markers: Vec::new(),
            width: 720,
            height: 480,
            legend: LegendPos::TopRight,
        }
    }

    /// Adds a series.
    pub fn series(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Sets the x axis scale.
    pub fn x_scale(mut self, s: Scale) -> Self {
        self.x_scale = s;
        self
    }

    /// Sets the y axis scale.
    pub fn y_scale(mut self, s: Scale) -> Self {
        self.y_scale = s;
        self
    }

    /// Fixes the shown x range.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the shown y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Adds a labelled vertical reference line at `x`.
    pub fn vline(mut self, x: f64, label: &str) -> Self {
        self.vlines.push((x, label.to_string()));
        self
    }

    /// Adds an annotated point.
    pub fn marker(mut self, m: Marker) -> Self {
        self.markers.push(m);
        self
    }

    /// Sets the figure size in pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// Sets the legend placement.
    pub fn legend(mut self, pos: LegendPos) -> Self {
        self.legend = pos;
        self
    }

    fn usable_range(r: Option<(f64, f64)>, scale: Scale) -> Option<(f64, f64)> {
        let (a, b) = r?;
        let (a, b) = (to_axis(a, scale)?, to_axis(b, scale)?);
        (a != b).then(|| {
            let (lo, hi) = (a.min(b), a.max(b));
            match scale {
                Scale::Linear => (lo, hi),
                Scale::Log10 => (10f64.powf(lo), 10f64.powf(hi)),
            }
        })
    }

    /// Legend rows: (series index, series) for series with a label.
    fn legend_rows(&self) -> Vec<(usize, &Series)> {
        if self.legend == LegendPos::Hidden {
            return Vec::new();
        }
        self.series
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.label.trim().is_empty())
            .collect()
    }

    fn legend_size(&self, rows: &[(usize, &Series)]) -> (f64, f64) {
        let t = Text::new(LEGEND_FONT);
        let tw = rows.iter().map(|(_, s)| t.width(&s.label)).fold(0.0, f64::max);
        (
            LEGEND_PAD + LEGEND_SAMPLE + 6.0 + tw + LEGEND_PAD,
            2.0 * 5.0 + LEGEND_ROW * rows.len() as f64,
        )
    }

    /// The data-to-pixel maps of the x and y axes as `to_svg` lays them out (for callers that
    /// place their own annotations, and for tests).
    pub fn axis_maps(&self) -> (AxisMap, AxisMap) {
        let (fr, _) = self.frame();
        (fr.xmap, fr.ymap)
    }

    /// Data extents, axes and plot rectangle, and whether any point can be drawn.
    pub(crate) fn frame(&self) -> (Frame, bool) {
        let (w, h) = (f64::from(self.width.max(160)), f64::from(self.height.max(120)));
        let (xs, ys) = (self.x_scale, self.y_scale);
        let fixed_x = Self::usable_range(self.x_range, xs);
        let fixed_y = Self::usable_range(self.y_range, ys);
        let mut xe = Extent::default();
        let mut ye = Extent::default();
        let in_fixed = |v: f64, r: Option<(f64, f64)>| r.is_none_or(|(a, b)| v >= a && v <= b);
        let add = |x: f64, y: f64, xe: &mut Extent, ye: &mut Extent| {
            if to_axis(x, xs).is_some() && to_axis(y, ys).is_some() && in_fixed(x, fixed_x) && in_fixed(y, fixed_y) {
                xe.add(x);
                ye.add(y);
            }
        };
        for s in &self.series {
            for &(x, y) in &s.points {
                add(x, y, &mut xe, &mut ye);
            }
        }
        let has_data = xe.get().is_some();
        for m in &self.markers {
            add(m.x, m.y, &mut xe, &mut ye);
        }
        if has_data {
            for (x, _) in &self.vlines {
                if to_axis(*x, xs).is_some() && in_fixed(*x, fixed_x) {
                    xe.add(*x);
                }
            }
        }
        let (x_range, x_ticks) = match fixed_x {
            Some(r) => axis_setup(Some(r), xs, false),
            None => axis_setup(xe.get(), xs, true),
        };
        let (y_range, y_ticks) = match (fixed_y, ys, ye.get()) {
            (Some(r), _, _) => axis_setup(Some(r), ys, false),
            // Linear y: 4 % headroom so curves do not run along the frame (an end at 0 stays at 0).
            (None, Scale::Linear, Some((lo, hi))) => {
                let (lo, hi) = pad_degenerate(lo, hi);
                let pad = 0.04 * (hi - lo);
                let lo = if lo == 0.0 { lo } else { lo - pad };
                let hi = if hi == 0.0 { hi } else { hi + pad };
                axis_setup(Some((lo, hi)), ys, false)
            }
            (None, _, r) => axis_setup(r, ys, true),
        };
        let rows = self.legend_rows();
        let extra_right = if self.legend == LegendPos::OutsideRight && !rows.is_empty() {
            self.legend_size(&rows).0 + 12.0
        } else {
            0.0
        };
        let frame = Frame::layout(FrameSpec {
            width: w,
            height: h,
            title: &self.title,
            x_label: &self.x_label,
            y_label: &self.y_label,
            x_range,
            x_scale: xs,
            x_ticks,
            y_range,
            y_scale: ys,
            y_ticks,
            extra_right,
        });
        (frame, has_data)
    }

    /// Pixel polylines of a series: broken at unusable points, clipped to the plot rectangle.
    pub(crate) fn series_pixels(fr: &Frame, s: &Series) -> Vec<Vec<(f64, f64)>> {
        let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut cur: Vec<(f64, f64)> = Vec::new();
        for &(x, y) in &s.points {
            match (fr.xmap.map(x), fr.ymap.map(y)) {
                (Some(px), Some(py)) => cur.push((px, py)),
                _ => {
                    if !cur.is_empty() {
                        runs.push(std::mem::take(&mut cur));
                    }
                }
            }
        }
        if !cur.is_empty() {
            runs.push(cur);
        }
        let rect = (fr.x0, fr.y0, fr.x1, fr.y1);
        runs.iter().flat_map(|r| clip_polyline(r, rect)).collect()
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> String {
        let (fr, has_data) = self.frame();
        let mut svg = Svg::new(fr.width, fr.height);
        generator_comment(&mut svg, "line plot");
        fr.draw_grid(&mut svg);

        let mut drawn: Vec<Vec<(f64, f64)>> = Vec::new();
        for (i, s) in self.series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let runs = Self::series_pixels(&fr, s);
            let with_line = !matches!(s.style, LineStyle::Markers);
            let with_markers = matches!(s.style, LineStyle::Markers | LineStyle::LineAndMarkers);
            if with_line {
                let attrs = line_attrs(colour, s.style);
                for r in &runs {
                    if r.len() >= 2 {
                        svg.polyline(r, &attrs);
                    } else if let Some(&(x, y)) = r.first() {
                        // an isolated point between gaps: a dot, so it is not lost
                        svg.path(&marker_path(0, x, y, 0.8 * LINE_WIDTH), &format!(r#"fill="{colour}""#));
                    }
                }
            }
            if with_markers {
                let mut d = String::new();
                for &(x, y) in &s.points {
                    if let (Some(px), Some(py)) = (fr.xmap.map(x), fr.ymap.map(y))
                        && fr.inside(px, py, 0.5)
                    {
                        d.push_str(&marker_path(i, px, py, MARKER_R));
                    }
                }
                svg.path(&d, &marker_attrs(colour, i));
            }
            drawn.extend(runs);
        }

        let rows = self.legend_rows();
        let legend_rect = (!rows.is_empty()).then(|| self.legend_rect(&fr, &rows, &drawn));

        self.draw_vlines(&mut svg, &fr, legend_rect, &drawn);
        draw_markers(&mut svg, &fr, &self.markers);
        fr.draw_axes(&mut svg, &self.x_label, &self.y_label);
        if let Some(r) = legend_rect {
            self.draw_legend(&mut svg, r, &rows);
        }
        fr.draw_title(&mut svg, &self.title);
        if !has_data {
            fr.draw_no_data(&mut svg);
        }
        svg.finish()
    }

    /// Legend box `(x, y, w, h)`.
    fn legend_rect(&self, fr: &Frame, rows: &[(usize, &Series)], drawn: &[Vec<(f64, f64)>]) -> (f64, f64, f64, f64) {
        let (w, h) = self.legend_size(rows);
        let inset = 8.0;
        let corner = |p: LegendPos| match p {
            LegendPos::TopLeft => (fr.x0 + inset, fr.y0 + inset),
            LegendPos::BottomRight => (fr.x1 - inset - w, fr.y1 - inset - h),
            LegendPos::BottomLeft => (fr.x0 + inset, fr.y1 - inset - h),
            LegendPos::OutsideRight => (fr.x1 + 12.0, fr.y0),
            _ => (fr.x1 - inset - w, fr.y0 + inset),
        };
        if self.legend != LegendPos::Best {
            let (x, y) = corner(self.legend);
            return (x, y, w, h);
        }
        let mut best = (usize::MAX, (0.0, 0.0));
        for p in [
            LegendPos::TopRight,
            LegendPos::TopLeft,
            LegendPos::BottomRight,
            LegendPos::BottomLeft,
        ] {
            let (x, y) = corner(p);
            let hits = covered_samples(drawn, (x - 4.0, y - 4.0, x + w + 4.0, y + h + 4.0))
                + self
                    .markers
                    .iter()
                    .filter_map(|m| Some((fr.xmap.map(m.x)?, fr.ymap.map(m.y)?)))
                    .filter(|&(mx, my)| mx >= x - 30.0 && mx <= x + w + 30.0 && my >= y - 15.0 && my <= y + h + 15.0)
                    .count()
                    * 50;
            if hits < best.0 {
                best = (hits, (x, y));
            }
        }
        (best.1.0, best.1.1, w, h)
    }

    fn draw_legend(&self, svg: &mut Svg, (x, y, w, h): (f64, f64, f64, f64), rows: &[(usize, &Series)]) {
        svg.rect(
            x,
            y,
            w,
            h,
            r##"fill="#ffffff" fill-opacity="0.92" stroke="#b0b0b0" stroke-width="0.8" rx="2""##,
        );
        let t = Text::new(LEGEND_FONT).centred();
        for (row, &(i, s)) in rows.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let cy = y + 5.0 + LEGEND_ROW * (row as f64 + 0.5);
            let (sx0, sx1) = (x + LEGEND_PAD, x + LEGEND_PAD + LEGEND_SAMPLE);
            if !matches!(s.style, LineStyle::Markers) {
                svg.line(sx0, cy, sx1, cy, &line_attrs(colour, s.style));
            }
            if matches!(s.style, LineStyle::Markers | LineStyle::LineAndMarkers) {
                svg.path(
                    &marker_path(i, 0.5 * (sx0 + sx1), cy, MARKER_R),
                    &marker_attrs(colour, i),
                );
            }
            svg.text(sx1 + 6.0, cy, &s.label, &t);
        }
    }

    fn draw_vlines(&self, svg: &mut Svg, fr: &Frame, legend: Option<(f64, f64, f64, f64)>, drawn: &[Vec<(f64, f64)>]) {
        let t = Text::new(11.0).fill("#333333").halo("#ffffff");
        for (x, label) in &self.vlines {
            let Some(px) = fr.xmap.map(*x) else { continue };
            if px < fr.x0 - 0.5 || px > fr.x1 + 0.5 {
                continue;
            }
            svg.line(
                px,
                fr.y0,
                px,
                fr.y1,
                r##"stroke="#555555" stroke-width="1.2" stroke-dasharray="5 3""##,
            );
            if label.is_empty() {
                continue;
            }
            // Rotated label along the line, left of it (right of it near the left frame edge), at the
            // top or the bottom end, whichever crosses less of the data and is clear of the legend.
            let lw = t.width(label).min(fr.y1 - fr.y0 - 12.0);
            let bx = if px - fr.x0 < 18.0 {
                px + 4.0 + 0.8 * t.size
            } else {
                px - 4.0
            };
            let band = (bx - 0.8 * t.size, bx + 0.3 * t.size);
            let score = |b: (f64, f64, f64, f64)| {
                let on_legend =
                    legend.is_some_and(|(lx, ly, lw_, lh)| b.0 < lx + lw_ && b.2 > lx && b.1 < ly + lh && b.3 > ly);
                covered_samples(drawn, b) + if on_legend { 100_000 } else { 0 }
            };
            let top = score((band.0, fr.y0 + 4.0, band.1, fr.y0 + 8.0 + lw));
            let bottom = score((band.0, fr.y1 - 8.0 - lw, band.1, fr.y1 - 4.0));
            let (y, anchor) = if bottom < top {
                (fr.y1 - 6.0, Anchor::Start)
            } else {
                (fr.y0 + 6.0, Anchor::End)
            };
            svg.text(bx, y, label, &t.clone().anchor(anchor).rotate(-90.0));
        }
    }
}

/// Draws annotated points: a ring with a dot, and the label beside it (kept inside the plot).
pub(crate) fn draw_markers(svg: &mut Svg, fr: &Frame, markers: &[Marker]) {
    let t = Text::new(11.0).fill("#111111").halo("#ffffff");
    for m in markers {
        let (Some(px), Some(py)) = (fr.xmap.map(m.x), fr.ymap.map(m.y)) else {
            continue;
        };
        if !fr.inside(px, py, 0.5) {
            continue;
        }
        svg.raw(&format!(
            r##"<circle cx="{x}" cy="{y}" r="5" fill="#ffffff" stroke="#000000" stroke-width="1.6"/>
<circle cx="{x}" cy="{y}" r="1.6" fill="#000000"/>
"##,
            x = num(px),
            y = num(py)
        ));
        if m.label.is_empty() {
            continue;
        }
        let w = t.width(&m.label);
        let right = px + 9.0 + w <= fr.x1 - 2.0;
        let above = py - 9.0 - t.size >= fr.y0 + 2.0;
        let (tx, anchor) = if right {
            (px + 8.0, Anchor::Start)
        } else {
            (px - 8.0, Anchor::End)
        };
        let ty = if above { py - 8.0 } else { py + 8.0 + 0.8 * t.size };
        svg.text(tx, ty, &m.label, &t.clone().anchor(anchor));
    }
}

fn line_attrs(colour: &str, style: LineStyle) -> String {
    let dash = match style {
        LineStyle::Dashed => r#" stroke-dasharray="7 4""#,
        LineStyle::Dotted => r#" stroke-dasharray="1.2 3.6""#,
        _ => "",
    };
    format!(
        r#"stroke="{colour}" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round"{dash}"#,
        num(LINE_WIDTH)
    )
}

/// Filled shapes for the first palette cycle, hollow ones after.
fn marker_attrs(colour: &str, series_index: usize) -> String {
    if series_index < PALETTE.len() {
        format!(r#"fill="{colour}" stroke="{colour}" stroke-width="0.8""#)
    } else {
        format!(r##"fill="#ffffff" stroke="{colour}" stroke-width="1.4""##)
    }
}

/// Path data of marker shape `shape` (circle, square, triangle, diamond, inverted triangle) of
/// radius `r` at `(x, y)`.
fn marker_path(shape: usize, x: f64, y: f64, r: f64) -> String {
    match shape % 5 {
        0 => format!(
            "M{} {}a{r} {r} 0 1 0 {d} 0a{r} {r} 0 1 0 -{d} 0Z",
            num(x - r),
            num(y),
            r = num(r),
            d = num(2.0 * r)
        ),
        1 => {
            let s = 0.9 * r;
            format!("M{} {}h{d}v{d}h-{d}Z", num(x - s), num(y - s), d = num(2.0 * s))
        }
        2 => {
            let s = 1.2 * r;
            format!(
                "M{} {}L{} {}L{} {}Z",
                num(x),
                num(y - s),
                num(x + 0.87 * s),
                num(y + 0.5 * s),
                num(x - 0.87 * s),
                num(y + 0.5 * s)
            )
        }
        3 => {
            let s = 1.25 * r;
            format!(
                "M{} {}L{} {}L{} {}L{} {}Z",
                num(x),
                num(y - s),
                num(x + s),
                num(y),
                num(x),
                num(y + s),
                num(x - s),
                num(y)
            )
        }
        _ => {
            let s = 1.2 * r;
            format!(
                "M{} {}L{} {}L{} {}Z",
                num(x),
                num(y + s),
                num(x + 0.87 * s),
                num(y - 0.5 * s),
                num(x - 0.87 * s),
                num(y - 0.5 * s)
            )
        }
    }
}

/// Number of samples (every ~4 px along the drawn polylines) inside `(x0, y0, x1, y1)`.
fn covered_samples(lines: &[Vec<(f64, f64)>], (x0, y0, x1, y1): (f64, f64, f64, f64)) -> usize {
    let inside = |(x, y): (f64, f64)| x >= x0 && x <= x1 && y >= y0 && y <= y1;
    let mut n = 0;
    for l in lines {
        if l.len() == 1 && inside(l[0]) {
            n += 1;
        }
        for w in l.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let steps = ((len / 4.0).ceil() as usize).clamp(1, 2000);
            for k in 0..steps {
                let f = k as f64 / steps as f64;
                if inside((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1))) {
                    n += 1;
                }
            }
        }
    }
    n
}

/// Running min/max of finite values.
#[derive(Clone, Copy, Debug, Default)]
struct Extent(Option<(f64, f64)>);

impl Extent {
    fn add(&mut self, v: f64) {
        self.0 = Some(match self.0 {
            None => (v, v),
            Some((a, b)) => (a.min(v), b.max(v)),
        });
    }
    fn get(&self) -> Option<(f64, f64)> {
        self.0
    }
}

/// A segment clipped to a rectangle: its end points and whether each was moved.
struct Clipped {
    a: (f64, f64),
    b: (f64, f64),
    a_moved: bool,
    b_moved: bool,
}

/// Liang–Barsky clip of segment `a`-`b` to the rectangle `(x0, y0, x1, y1)`.
fn clip_segment(a: (f64, f64), b: (f64, f64), (x0, y0, x1, y1): (f64, f64, f64, f64)) -> Option<Clipped> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - x0), (dx, x1 - a.0), (-dy, a.1 - y0), (dy, y1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 || !t0.is_finite() || !t1.is_finite() {
        return None;
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    Some(Clipped {
        a: if t0 > 0.0 { at(t0) } else { a },
        b: if t1 < 1.0 { at(t1) } else { b },
        a_moved: t0 > 0.0,
        b_moved: t1 < 1.0,
    })
}

/// Clips a pixel polyline to the rectangle, splitting it where it leaves and re-enters.
pub(crate) fn clip_polyline(pts: &[(f64, f64)], rect: (f64, f64, f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let (x0, y0, x1, y1) = rect;
    let mut out = Vec::new();
    if pts.len() == 1 {
        let (x, y) = pts[0];
        if x >= x0 && x <= x1 && y >= y0 && y <= y1 {
            out.push(pts.to_vec());
        }
        return out;
    }
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for w in pts.windows(2) {
        match clip_segment(w[0], w[1], rect) {
            Some(Clipped { a, b, a_moved, b_moved }) => {
                if cur.is_empty() || a_moved {
                    if cur.len() >= 2 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(a);
                }
                cur.push(b);
                if b_moved {
                    out.push(std::mem::take(&mut cur));
                }
            }
            None => {
                if cur.len() >= 2 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() >= 2 {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::xml_check::check_xml;

    fn first_polyline_point(svg: &str) -> (f64, f64) {
        let i = svg.find("<polyline points=\"").expect("a polyline") + "<polyline points=\"".len();
        let rest = &svg[i..];
        let first = rest.split([' ', '"']).next().unwrap();
        let (x, y) = first.split_once(',').unwrap();
        (x.parse().unwrap(), y.parse().unwrap())
    }

    fn four_series() -> LinePlot {
        let mut p = LinePlot::new("Step response", "time t (s)", "pressure p (kPa)").vline(0.35, "valve closes");
        for (k, style) in [
            LineStyle::Solid,
            LineStyle::Dashed,
            LineStyle::Dotted,
            LineStyle::LineAndMarkers,
        ]
        .into_iter()
        .enumerate()
        {
            let tau = 0.05 + 0.04 * k as f64;
            let pts = (0..=40)
                .map(|i| {
                    let t = i as f64 * 0.025;
                    (t, 600.0 * (1.0 - (-t / tau).exp()))
                })
                .collect();
            p = p.series(Series::new(&format!("\u{03c4} = {:.2} s", tau), pts).style(style));
        }
        p
    }

    #[test]
    fn svg_is_well_formed_and_labelled() {
        let svg = four_series().to_svg();
        check_xml(&svg).unwrap();
        assert!(svg.contains("Step response"));
        assert!(svg.contains("time t (s)"));
        assert!(svg.contains("pressure p (kPa)"));
        assert!(svg.contains("valve closes"));
        assert!(svg.contains(r#"width="720" height="480""#));
        assert!(svg.contains(r#"font-family="sans-serif""#));
        assert_eq!(svg.matches("<polyline").count(), 4);
    }

    #[test]
    fn labels_are_escaped() {
        let p = LinePlot::new("a<b & c>d", "x \"q\" <&>", "y 'z'")
            .series(Series::new("<&>", vec![(0.0, 1.0), (1.0, 2.0)]))
            .vline(0.5, "t<&>")
            .marker(Marker::new(0.5, 1.5, "<opt>"));
        let svg = p.to_svg();
        check_xml(&svg).unwrap();
        assert!(svg.contains("a&lt;b &amp; c&gt;d"));
        assert!(svg.contains("x &quot;q&quot; &lt;&amp;&gt;"));
        assert!(svg.contains("&lt;&amp;&gt;"));
        assert!(!svg.contains("<&>") && !svg.contains("a<b"));
    }

    #[test]
    fn first_point_maps_to_expected_pixel() {
        let p = LinePlot::new("t", "x", "y")
            .x_range(0.0, 10.0)
            .y_range(0.0, 100.0)
            .series(Series::new("s", vec![(2.5, 25.0), (5.0, 50.0)]));
        let (fr, has) = p.frame();
        assert!(has);
        let (xm, ym) = p.axis_maps();
        // the data range spans exactly the frame
        assert_eq!(xm.map(0.0), Some(fr.x0));
        assert_eq!(xm.map(10.0), Some(fr.x1));
        assert_eq!(ym.map(0.0), Some(fr.y1));
        assert_eq!(ym.map(100.0), Some(fr.y0));
        let ex = fr.x0 + 0.25 * (fr.x1 - fr.x0);
        let ey = fr.y1 - 0.25 * (fr.y1 - fr.y0);
        let (px, py) = first_polyline_point(&p.to_svg());
        assert!(
            (px - ex).abs() < 0.01 && (py - ey).abs() < 0.01,
            "({px}, {py}) vs ({ex}, {ey})"
        );
    }

    #[test]
    fn log_axis_maps_decades_evenly() {
        let p = LinePlot::new("t", "x", "y")
            .x_scale(Scale::Log10)
            .x_range(10.0, 1000.0)
            .y_range(0.0, 1.0)
            .series(Series::new("s", vec![(100.0, 0.5), (1000.0, 1.0)]));
        let (fr, _) = p.frame();
        let (px, py) = first_polyline_point(&p.to_svg());
        assert!((px - 0.5 * (fr.x0 + fr.x1)).abs() < 0.01);
        assert!((py - 0.5 * (fr.y0 + fr.y1)).abs() < 0.01);
        let svg = p.to_svg();
        assert!(svg.contains(">100</text>") && svg.contains(">1000</text>"));
    }

    #[test]
    fn non_finite_points_break_the_line() {
        let pts = vec![
            (0.0, 0.0),
            (1.0, 1.0),
            (2.0, f64::NAN),
            (3.0, 3.0),
            (4.0, 4.0),
            (f64::INFINITY, 1.0),
            (5.0, 5.0),
        ];
        let p = LinePlot::new("gaps", "x", "y").series(Series::new("s", pts));
        let svg = p.to_svg();
        check_xml(&svg).unwrap();
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        // log axis: non-positive values are gaps too
        let p = LinePlot::new("log", "x", "y").y_scale(Scale::Log10).series(Series::new(
            "s",
            vec![(0.0, 1.0), (1.0, 10.0), (2.0, 0.0), (3.0, 100.0), (4.0, 1000.0)],
        ));
        let svg = p.to_svg();
        check_xml(&svg).unwrap();
        assert_eq!(svg.matches("<polyline").count(), 2);
    }

    #[test]
    fn empty_and_nan_data_give_a_no_data_plot() {
        for p in [
            LinePlot::new("empty", "x", "y"),
            LinePlot::new("empty series", "x", "y").series(Series::new("a", vec![])),
            LinePlot::new("nan", "x", "y").series(Series::new("a", vec![(f64::NAN, f64::NAN); 5])),
            LinePlot::new("log of negatives", "x", "y")
                .y_scale(Scale::Log10)
                .series(Series::new("a", vec![(1.0, -1.0)])),
        ] {
            let svg = p.to_svg();
            check_xml(&svg).unwrap();
            assert!(svg.contains("no data"), "{}", p.title);
        }
        let ok = LinePlot::new("data", "x", "y")
            .series(Series::new("a", vec![(0.0, 1.0), (1.0, 2.0)]))
            .to_svg();
        assert!(!ok.contains("no data"));
    }

    #[test]
    fn flat_series_gets_a_padded_range() {
        let p = LinePlot::new("flat", "x", "y").series(Series::new("a", vec![(0.0, 3.0), (1.0, 3.0), (2.0, 3.0)]));
        let (fr, _) = p.frame();
        assert!(fr.ymap.lo < 3.0 && fr.ymap.hi > 3.0);
        let y = fr.ymap.map(3.0).unwrap();
        assert!(y > fr.y0 + 10.0 && y < fr.y1 - 10.0);
        check_xml(&p.to_svg()).unwrap();
    }

    #[test]
    fn huge_values_are_clipped_not_emitted() {
        let p = LinePlot::new("clip", "x", "y")
            .y_range(0.0, 1.0)
            .series(Series::new("a", vec![(0.0, 0.5), (1.0, 1e300), (2.0, 0.5)]));
        let svg = p.to_svg();
        check_xml(&svg).unwrap();
        let (fr, _) = p.frame();
        let i = svg.find("<polyline points=\"").unwrap() + 18;
        let pts = &svg[i..i + svg[i..].find('"').unwrap()];
        for xy in pts.split(' ') {
            let (_, y) = xy.split_once(',').unwrap();
            let y: f64 = y.parse().unwrap();
            assert!(y >= fr.y0 - 0.01 && y <= fr.y1 + 0.01, "{pts}");
        }
    }

    #[test]
    fn clipping_splits_where_the_line_leaves() {
        let r = (0.0, 0.0, 10.0, 10.0);
        let out = clip_polyline(&[(1.0, 5.0), (5.0, 20.0), (9.0, 5.0)], r);
        assert_eq!(out.len(), 2);
        assert_eq!(out[0][0], (1.0, 5.0));
        assert!((out[0][1].1 - 10.0).abs() < 1e-12);
        assert_eq!(*out[1].last().unwrap(), (9.0, 5.0));
        assert!(clip_polyline(&[(20.0, 20.0), (30.0, 30.0)], r).is_empty());
        assert_eq!(clip_polyline(&[(1.0, 1.0), (2.0, 2.0), (3.0, 1.0)], r).len(), 1);
    }

    #[test]
    fn legend_positions_and_styles() {
        for pos in [
            LegendPos::TopLeft,
            LegendPos::BottomLeft,
            LegendPos::BottomRight,
            LegendPos::Best,
            LegendPos::OutsideRight,
            LegendPos::Hidden,
        ] {
            let mut p = four_series()
                .legend(pos)
                .series(Series::new("m", vec![(0.5, 100.0)]).style(LineStyle::Markers));
            p.markers.push(Marker::new(0.2, 300.0, "optimum"));
            let svg = p.to_svg();
            check_xml(&svg).unwrap();
            assert_eq!(svg.contains(">m</text>"), pos != LegendPos::Hidden);
        }
        // Best avoids the corners the data runs through (here bottom left and top right)
        let line = |k: f64| {
            Series::new(
                &format!("k = {k}"),
                (0..=50).map(|i| (i as f64, k * i as f64)).collect(),
            )
        };
        let p = LinePlot::new("t", "x", "y")
            .series(line(1.0))
            .series(line(0.9))
            .legend(LegendPos::Best);
        let (fr, _) = p.frame();
        let rows = p.legend_rows();
        let drawn: Vec<_> = p.series.iter().flat_map(|s| LinePlot::series_pixels(&fr, s)).collect();
        let (x, y, _, _) = p.legend_rect(&fr, &rows, &drawn);
        assert!(y < 0.5 * (fr.y0 + fr.y1) && x < 0.5 * (fr.x0 + fr.x1), "({x}, {y})");
    }
}
