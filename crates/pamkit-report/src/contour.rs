//! Contour maps: a heat map of a grid with iso-lines (marching squares) and a colour bar.

use std::collections::HashMap;

use crate::axes::{
    FRAME_COLOUR, Frame, FrameSpec, TICK_FONT, TICK_GAP, axis_setup, from_axis, generator_comment, to_axis,
};
use crate::svg::{Anchor, Svg, Text, num};
use crate::svg_plot::draw_markers;
use crate::ticks::{fmt_linear, nice_ticks_step, pad_degenerate};
use crate::{AxisMap, Marker, Scale};

/// Colour of cells whose value is not finite.
const INFEASIBLE_GREY: &str = "#c4c4c4";
const BAR_GAP: f64 = 18.0;
const BAR_WIDTH: f64 = 14.0;
const LEVEL_FONT: f64 = 10.0;

/// Viridis (matplotlib) sampled at ten evenly spaced points.
const VIRIDIS: [(u8, u8, u8); 10] = [
    (0x44, 0x01, 0x54),
    (0x48, 0x28, 0x78),
    (0x3e, 0x49, 0x89),
    (0x31, 0x68, 0x8e),
    (0x26, 0x82, 0x8e),
    (0x1f, 0x9e, 0x89),
    (0x35, 0xb7, 0x79),
    (0x6e, 0xce, 0x58),
    (0xb5, 0xde, 0x2b),
    (0xfd, 0xe7, 0x25),
];

/// The viridis colour at `t` in `[0, 1]` (clamped; NaN gives the low end).
pub fn viridis(t: f64) -> (u8, u8, u8) {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let f = t * (VIRIDIS.len() - 1) as f64;
    let i = (f.floor() as usize).min(VIRIDIS.len() - 2);
    let w = f - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + w * (f64::from(q) - f64::from(p))).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn hex((r, g, b): (u8, u8, u8)) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// White or near-black, whichever contrasts more with `c` (WCAG relative luminance).
fn contrasting((r, g, b): (u8, u8, u8)) -> &'static str {
    let lin = |c: u8| {
        let c = f64::from(c) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let l = 0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b);
    if 1.05 / (l + 0.05) >= (l + 0.05) / 0.05 {
        "#ffffff"
    } else {
        "#1a1a1a"
    }
}

/// A filled contour map of `z[iy][ix]` over the grid `x` (columns) by `y` (rows).
#[derive(Clone, Debug, PartialEq)]
pub struct ContourPlot {
    /// Title above the map.
    pub title: String,
    /// Label of the x axis (the quantity and its unit).
    pub x_label: String,
    /// Label of the y axis (the quantity and its unit).
    pub y_label: String,
    /// Label of the colour bar (the quantity and its unit).
    pub z_label: String,
    /// Grid coordinates of the columns, monotonic.
    pub x: Vec<f64>,
    /// Grid coordinates of the rows, monotonic.
    pub y: Vec<f64>,
    /// Values, `z[iy][ix]`; non-finite values are drawn grey ("infeasible").
    pub z: Vec<Vec<f64>>,
    /// Scale of the x axis; on a log axis cells are placed by the logarithm of the grid values.
    pub x_scale: Scale,
    /// Scale of the y axis, as for `x_scale`.
    pub y_scale: Scale,
    /// Wanted number of iso-lines (rounded to nice values; 0 for none).
    pub levels: usize,
    /// Annotated points, e.g. the optimum.
    pub markers: Vec<Marker>,
    /// Figure width in pixels.
    pub width: u32,
    /// Figure height in pixels.
    pub height: u32,
}

impl ContourPlot {
    /// A 720 x 480 map with linear axes and about 10 iso-lines.
    pub fn new(
        title: &str,
        x_label: &str,
        y_label: &str,
        z_label: &str,
        x: Vec<f64>,
        y: Vec<f64>,
        z: Vec<Vec<f64>>,
    ) -> Self {
        Self {
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            z_label: z_label.to_string(),
            x,
            y,
            z,
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            levels: 10,
            markers: Vec::new(),
            width: 720,
            height: 480,
        }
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

    /// Sets the wanted number of iso-lines.
    pub fn levels(mut self, n: usize) -> Self {
        self.levels = n;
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

    fn zat(&self, ix: usize, iy: usize) -> f64 {
        zat(&self.z, ix, iy)
    }

    /// Everything `to_svg` needs, computed once.
    fn prepare(&self) -> Prepared {
        let (w, h) = (f64::from(self.width.max(200)), f64::from(self.height.max(140)));
        let u: Vec<f64> = self
            .x
            .iter()
            .map(|&v| to_axis(v, self.x_scale).unwrap_or(f64::NAN))
            .collect();
        let v: Vec<f64> = self
            .y
            .iter()
            .map(|&v| to_axis(v, self.y_scale).unwrap_or(f64::NAN))
            .collect();
        let ub = cell_bounds(&u);
        let vb = cell_bounds(&v);
        let span = |b: &[Option<(f64, f64)>]| {
            b.iter().flatten().fold(None, |acc: Option<(f64, f64)>, &(a, c)| {
                let (lo, hi) = (a.min(c), a.max(c));
                Some(acc.map_or((lo, hi), |(p, q)| (p.min(lo), q.max(hi))))
            })
        };
        let (us, vs) = (span(&ub), span(&vb));
        let mut zr: Option<(f64, f64)> = None;
        let mut any_infeasible = false;
        for (iy, vb) in vb.iter().enumerate() {
            for (ix, ub) in ub.iter().enumerate() {
                if ub.is_none() || vb.is_none() {
                    continue;
                }
                let z = self.zat(ix, iy);
                if z.is_finite() {
                    zr = Some(zr.map_or((z, z), |(a, b)| (a.min(z), b.max(z))));
                } else {
                    any_infeasible = true;
                }
            }
        }
        let has_grid = us.is_some() && vs.is_some();
        let has_values = has_grid && zr.is_some();
        let to_data = |r: Option<(f64, f64)>, s: Scale| r.map(|(a, b)| (from_axis(a, s), from_axis(b, s)));
        let (x_range, x_ticks) = axis_setup(to_data(us, self.x_scale), self.x_scale, !has_grid);
        let (y_range, y_ticks) = axis_setup(to_data(vs, self.y_scale), self.y_scale, !has_grid);

        let (zlo, zhi) = zr.map_or((0.0, 1.0), |(a, b)| pad_degenerate(a, b));
        let (_, z_ticks) = axis_setup(Some((zlo, zhi)), Scale::Linear, false);
        let mut levels: Vec<(f64, String)> = Vec::new();
        if has_values
            && self.levels > 0
            && let Some(lt) = nice_ticks_step(zlo, zhi, self.levels, false)
        {
            let tol = (zhi - zlo) * 1e-9;
            let inside: Vec<f64> = lt
                .values
                .iter()
                .copied()
                .filter(|&l| l > zlo + tol && l < zhi - tol)
                .collect();
            let max_abs = inside.iter().fold(0.0f64, |m, l| m.max(l.abs()));
            levels = inside
                .iter()
                .map(|&l| (l, fmt_linear(l, lt.step, lt.exp, max_abs)))
                .collect();
        }

        // Colour bar column: bar, ticks, labels (or the "infeasible" key), z label.
        let tick_t = Text::new(TICK_FONT);
        let key_t = Text::new(11.0);
        let label_w = z_ticks.major.iter().map(|(_, s)| tick_t.width(s)).fold(0.0, f64::max);
        let key_w = if any_infeasible {
            key_t.width("infeasible") - 4.0
        } else {
            0.0
        };
        let col_w = label_w.max(key_w);
        let z_label_w = if self.z_label.is_empty() { 0.0 } else { 10.0 + 14.0 };
        let extra_right = if has_values {
            BAR_GAP + BAR_WIDTH + 4.0 + TICK_GAP + col_w + z_label_w - 8.0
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
            x_scale: self.x_scale,
            x_ticks,
            y_range,
            y_scale: self.y_scale,
            y_ticks,
            extra_right,
        });
        Prepared {
            frame,
            u,
            v,
            ub,
            vb,
            has_grid,
            has_values,
            any_infeasible,
            zlo,
            zhi,
            z_ticks,
            levels,
            col_w,
        }
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> String {
        let p = self.prepare();
        let fr = &p.frame;
        let mut svg = Svg::new(fr.width, fr.height);
        generator_comment(&mut svg, "contour plot");
        let norm = |z: f64| (z - p.zlo) / (p.zhi - p.zlo);

        if p.has_grid {
            self.draw_cells(&mut svg, &p);
        }
        if p.has_values {
            let mut labels: Vec<LabelSpot> = Vec::new();
            let label_every = if p.levels.len() > 6 { 2 } else { 1 };
            // Start labelling from the middle level so that the labelled set is symmetric.
            let mid = p.levels.len() / 2;
            for (li, (level, text)) in p.levels.iter().enumerate() {
                let bg = viridis(norm(*level));
                let ink = contrasting(bg);
                let lines: Vec<Vec<(f64, f64)>> = iso_lines(&p.u, &p.v, &self.z, *level)
                    .into_iter()
                    .map(|l| {
                        l.into_iter()
                            .map(|(a, b)| (fr.xmap.map_axis(a), fr.ymap.map_axis(b)))
                            .collect()
                    })
                    .collect();
                let attrs = format!(r#"stroke="{ink}" stroke-opacity="0.85" stroke-width="1" stroke-linejoin="round""#);
                for l in &lines {
                    svg.polyline(l, &attrs);
                }
                if li.abs_diff(mid) % label_every == 0 {
                    let t = Text::new(LEVEL_FONT)
                        .anchor(Anchor::Middle)
                        .centred()
                        .fill(ink)
                        .halo(&hex(bg));
                    let lw = t.width(text) + 4.0;
                    let mut by_len: Vec<&Vec<(f64, f64)>> = lines.iter().collect();
                    by_len.sort_by(|a, b| polyline_len(b).total_cmp(&polyline_len(a)));
                    if let Some(spot) = by_len.iter().take(3).find_map(|l| place_label(l, lw, &labels, fr)) {
                        svg.text(spot.x, spot.y, text, &t.clone().rotate(spot.angle));
                        labels.push(spot);
                    }
                }
            }
        }
        fr.draw_axes(&mut svg, &self.x_label, &self.y_label);
        if p.has_values {
            self.draw_colour_bar(&mut svg, &p);
        }
        draw_markers(&mut svg, fr, &self.markers);
        fr.draw_title(&mut svg, &self.title);
        if !p.has_grid {
            fr.draw_no_data(&mut svg);
        } else if !p.has_values {
            let t = Text::new(14.0)
                .anchor(Anchor::Middle)
                .centred()
                .italic()
                .fill("#444444")
                .halo("#ffffff");
            svg.text(
                0.5 * (fr.x0 + fr.x1),
                0.5 * (fr.y0 + fr.y1),
                "no data (no finite values)",
                &t,
            );
        }
        svg.finish()
    }

    /// Heat map cells, runs of equal colour in a row merged into one rectangle.
    fn draw_cells(&self, svg: &mut Svg, p: &Prepared) {
        let fr = &p.frame;
        let ov = 0.35; // overlap against hairline seams between cells
        svg.raw("<g stroke=\"none\">\n");
        for (iy, vb) in p.vb.iter().enumerate() {
            let Some((v0, v1)) = *vb else { continue };
            let (ya, yb) = (fr.ymap.map_axis(v0), fr.ymap.map_axis(v1));
            let (top, bottom) = (ya.min(yb) - ov, ya.max(yb) + ov);
            let mut run: Option<(f64, f64, String)> = None;
            let flush = |run: &mut Option<(f64, f64, String)>, svg: &mut Svg| {
                if let Some((l, r, c)) = run.take() {
                    svg.rect(l - ov, top, r - l + 2.0 * ov, bottom - top, &format!(r#"fill="{c}""#));
                }
            };
            for (ix, ub) in p.ub.iter().enumerate() {
                let Some((u0, u1)) = *ub else {
                    flush(&mut run, svg);
                    continue;
                };
                let (xa, xb) = (fr.xmap.map_axis(u0), fr.xmap.map_axis(u1));
                let (l, r) = (xa.min(xb), xa.max(xb));
                let z = self.zat(ix, iy);
                let c = if z.is_finite() {
                    hex(viridis((z - p.zlo) / (p.zhi - p.zlo)))
                } else {
                    INFEASIBLE_GREY.to_string()
                };
                match &mut run {
                    Some((_, rr, cc)) if *cc == c && (l - *rr).abs() < 0.01 => *rr = r,
                    _ => {
                        flush(&mut run, svg);
                        run = Some((l, r, c));
                    }
                }
            }
            flush(&mut run, svg);
        }
        svg.raw("</g>\n");
    }

    fn draw_colour_bar(&self, svg: &mut Svg, p: &Prepared) {
        let fr = &p.frame;
        let bx = fr.x1 + BAR_GAP;
        let key_h = 14.0;
        let (top, bottom) = (fr.y0, if p.any_infeasible { fr.y1 - key_h - 10.0 } else { fr.y1 });
        let mut stops = String::new();
        for (i, &c) in VIRIDIS.iter().enumerate() {
            let off = i as f64 / (VIRIDIS.len() - 1) as f64;
            stops.push_str(&format!(r#"<stop offset="{}" stop-color="{}"/>"#, num(off), hex(c)));
        }
        svg.raw(&format!(
            "<defs><linearGradient id=\"pamkit-viridis\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">{stops}</linearGradient></defs>\n"
        ));
        svg.rect(bx, top, BAR_WIDTH, bottom - top, r#"fill="url(#pamkit-viridis)""#);
        let zmap = AxisMap::new(p.zlo, p.zhi, Scale::Linear, bottom, top);
        // iso-levels marked across the bar
        let mut marks = String::new();
        for (level, _) in &p.levels {
            if let Some(y) = zmap.map(*level) {
                marks.push_str(&format!("M{} {}h{}", num(bx), num(y), num(BAR_WIDTH)));
            }
        }
        svg.path(
            &marks,
            r##"fill="none" stroke="#ffffff" stroke-opacity="0.7" stroke-width="0.8""##,
        );
        svg.rect(
            bx,
            top,
            BAR_WIDTH,
            bottom - top,
            &format!(r#"fill="none" stroke="{FRAME_COLOUR}" stroke-width="0.8""#),
        );
        let t = Text::new(TICK_FONT).centred();
        let mut ticks = String::new();
        for (v, s) in &p.z_ticks.major {
            let Some(y) = zmap.map(*v) else { continue };
            ticks.push_str(&format!("M{} {}h4", num(bx + BAR_WIDTH), num(y)));
            svg.text(bx + BAR_WIDTH + 4.0 + TICK_GAP, y, s, &t);
        }
        svg.path(
            &ticks,
            &format!(r#"fill="none" stroke="{FRAME_COLOUR}" stroke-width="1""#),
        );
        if p.any_infeasible {
            let ky = fr.y1 - key_h;
            svg.rect(
                bx,
                ky,
                BAR_WIDTH,
                key_h,
                &format!(r#"fill="{INFEASIBLE_GREY}" stroke="{FRAME_COLOUR}" stroke-width="0.8""#),
            );
            svg.text(
                bx + BAR_WIDTH + 4.0,
                ky + 0.5 * key_h,
                "infeasible",
                &Text::new(11.0).centred(),
            );
        }
        if !self.z_label.is_empty() {
            let x = bx + BAR_WIDTH + 4.0 + TICK_GAP + p.col_w + 10.0 + 7.0;
            let size = super::axes::fit_font(&self.z_label, bottom - top, 14.0);
            let t = Text::new(size).anchor(Anchor::Middle).rotate(-90.0).centred();
            svg.text(x, 0.5 * (top + bottom), &self.z_label, &t);
        }
    }
}

struct Prepared {
    frame: Frame,
    u: Vec<f64>,
    v: Vec<f64>,
    ub: Vec<Option<(f64, f64)>>,
    vb: Vec<Option<(f64, f64)>>,
    has_grid: bool,
    has_values: bool,
    any_infeasible: bool,
    zlo: f64,
    zhi: f64,
    z_ticks: super::axes::Ticks,
    levels: Vec<(f64, String)>,
    col_w: f64,
}

/// Cell extent of every grid coordinate (in axis units): halfway to its neighbours, mirrored at
/// the ends; `None` for unusable coordinates.
fn cell_bounds(t: &[f64]) -> Vec<Option<(f64, f64)>> {
    let ok = |i: Option<usize>| i.and_then(|i| t.get(i)).copied().filter(|v| v.is_finite());
    (0..t.len())
        .map(|i| {
            let c = t[i];
            if !c.is_finite() {
                return None;
            }
            let prev = ok(i.checked_sub(1));
            let next = ok(Some(i + 1));
            let single = if c == 0.0 { 0.5 } else { (0.1 * c.abs()).min(0.5) };
            let lo_half = prev
                .map(|p| 0.5 * (c - p))
                .or(next.map(|n| 0.5 * (n - c)))
                .unwrap_or(single);
            let hi_half = next.map(|n| 0.5 * (n - c)).unwrap_or(lo_half);
            Some((c - lo_half, c + hi_half))
        })
        .collect()
}

fn zat(z: &[Vec<f64>], ix: usize, iy: usize) -> f64 {
    z.get(iy).and_then(|r| r.get(ix)).copied().unwrap_or(f64::NAN)
}

/// A grid edge where an iso-line can cross: `H(ix, iy)` joins nodes `(ix, iy)`-`(ix + 1, iy)`,
/// `V(ix, iy)` joins `(ix, iy)`-`(ix, iy + 1)`. Neighbouring cells share edges, so their segments
/// meet at the same crossing point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Edge {
    H(usize, usize),
    V(usize, usize),
}

fn crossing(u: &[f64], v: &[f64], z: &[Vec<f64>], e: Edge, level: f64) -> (f64, f64) {
    match e {
        Edge::H(ix, iy) => {
            let (za, zb) = (zat(z, ix, iy), zat(z, ix + 1, iy));
            let t = (level - za) / (zb - za);
            (u[ix] + t * (u[ix + 1] - u[ix]), v[iy])
        }
        Edge::V(ix, iy) => {
            let (za, zb) = (zat(z, ix, iy), zat(z, ix, iy + 1));
            let t = (level - za) / (zb - za);
            (u[ix], v[iy] + t * (v[iy + 1] - v[iy]))
        }
    }
}

/// Marching squares: the crossed edge pairs of every cell. A node counts as inside when
/// `z >= level`. Cells with a non-finite corner or coordinate are skipped. Saddle cells (opposite
/// corners inside) are resolved by the mean of the four corners: if the centre is on the same side
/// as corner `(ix, iy)`, that diagonal is connected and the other two corners are cut off.
fn segment_edges(u: &[f64], v: &[f64], z: &[Vec<f64>], level: f64) -> Vec<(Edge, Edge)> {
    let mut out = Vec::new();
    if !level.is_finite() {
        return out;
    }
    for iy in 0..v.len().saturating_sub(1) {
        for ix in 0..u.len().saturating_sub(1) {
            if !(u[ix].is_finite() && u[ix + 1].is_finite() && v[iy].is_finite() && v[iy + 1].is_finite()) {
                continue;
            }
            // corners counter-clockwise from (ix, iy); edges: bottom, right, top, left
            let c = [
                zat(z, ix, iy),
                zat(z, ix + 1, iy),
                zat(z, ix + 1, iy + 1),
                zat(z, ix, iy + 1),
            ];
            if c.iter().any(|z| !z.is_finite()) {
                continue;
            }
            let b = c.map(|z| z >= level);
            let e = [
                Edge::H(ix, iy),
                Edge::V(ix + 1, iy),
                Edge::H(ix, iy + 1),
                Edge::V(ix, iy),
            ];
            let crossed = [b[0] != b[1], b[1] != b[2], b[2] != b[3], b[3] != b[0]];
            let idx: Vec<usize> = (0..4).filter(|&i| crossed[i]).collect();
            match idx.len() {
                2 => out.push((e[idx[0]], e[idx[1]])),
                4 => {
                    let centre = 0.25 * (c[0] + c[1] + c[2] + c[3]) >= level;
                    if centre == b[0] {
                        // corners 0 and 2 joined through the centre: cut off corners 1 and 3
                        out.push((e[0], e[1]));
                        out.push((e[2], e[3]));
                    } else {
                        // corners 1 and 3 joined: cut off corners 0 and 2
                        out.push((e[3], e[0]));
                        out.push((e[1], e[2]));
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Iso-line segments of `z[iy][ix]` at `level` over the grid `u` (columns) x `v` (rows), in the
/// grid's coordinates (pass `log10` of the values for a log axis). One segment per crossed cell
/// (two in saddle cells), end points linearly interpolated along the cell edges.
pub fn iso_segments(u: &[f64], v: &[f64], z: &[Vec<f64>], level: f64) -> Vec<((f64, f64), (f64, f64))> {
    segment_edges(u, v, z, level)
        .into_iter()
        .map(|(a, b)| (crossing(u, v, z, a, level), crossing(u, v, z, b, level)))
        .collect()
}

/// [`iso_segments`] joined into polylines: open lines run from boundary to boundary (or to a
/// skipped cell), closed loops end at their first point.
pub fn iso_lines(u: &[f64], v: &[f64], z: &[Vec<f64>], level: f64) -> Vec<Vec<(f64, f64)>> {
    let segs = segment_edges(u, v, z, level);
    let mut at: HashMap<Edge, Vec<usize>> = HashMap::new();
    for (i, &(a, b)) in segs.iter().enumerate() {
        at.entry(a).or_default().push(i);
        at.entry(b).or_default().push(i);
    }
    let mut used = vec![false; segs.len()];
    let mut chains: Vec<Vec<Edge>> = Vec::new();
    let walk = |start: Edge, used: &mut Vec<bool>| {
        let mut chain = vec![start];
        let mut cur = start;
        while let Some(&s) = at.get(&cur).and_then(|l| l.iter().find(|&&s| !used[s])) {
            used[s] = true;
            let (a, b) = segs[s];
            cur = if a == cur { b } else { a };
            chain.push(cur);
        }
        chain
    };
    // open lines first, from an end (an edge used by one segment only)
    for i in 0..segs.len() {
        for end in [segs[i].0, segs[i].1] {
            if !used[i] && at[&end].len() == 1 {
                chains.push(walk(end, &mut used));
            }
        }
    }
    for i in 0..segs.len() {
        if !used[i] {
            chains.push(walk(segs[i].0, &mut used));
        }
    }
    chains
        .into_iter()
        .filter(|c| c.len() >= 2)
        .map(|c| c.into_iter().map(|e| crossing(u, v, z, e, level)).collect())
        .collect()
}

fn polyline_len(l: &[(f64, f64)]) -> f64 {
    l.windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).sum()
}

/// A placed level label: centre and angle.
#[derive(Clone, Copy, Debug)]
struct LabelSpot {
    x: f64,
    y: f64,
    angle: f64,
    w: f64,
}

/// Where to write a level label of width `w` on pixel polyline `l`: a point along it away from
/// other labels and the frame, rotated along the line (kept readable, never upside down).
fn place_label(l: &[(f64, f64)], w: f64, placed: &[LabelSpot], fr: &Frame) -> Option<LabelSpot> {
    let total = polyline_len(l);
    if total < 2.5 * w {
        return None;
    }
    let point_at = |s: f64| {
        let mut acc = 0.0;
        for seg in l.windows(2) {
            let d = (seg[1].0 - seg[0].0).hypot(seg[1].1 - seg[0].1);
            if acc + d >= s && d > 0.0 {
                let f = (s - acc) / d;
                return (
                    seg[0].0 + f * (seg[1].0 - seg[0].0),
                    seg[0].1 + f * (seg[1].1 - seg[0].1),
                );
            }
            acc += d;
        }
        *l.last().unwrap_or(&(0.0, 0.0))
    };
    for frac in [0.5, 0.35, 0.65, 0.2, 0.8] {
        let s = frac * total;
        let (x, y) = point_at(s);
        let (a, b) = (point_at(s - 0.5 * w), point_at(s + 0.5 * w));
        let mut angle = (b.1 - a.1).atan2(b.0 - a.0).to_degrees();
        if angle > 90.0 {
            angle -= 180.0;
        } else if angle < -90.0 {
            angle += 180.0;
        }
        let margin = 0.5 * w + 3.0;
        if x < fr.x0 + margin || x > fr.x1 - margin || y < fr.y0 + margin || y > fr.y1 - margin {
            continue;
        }
        if placed.iter().any(|p| (p.x - x).hypot(p.y - y) < 0.5 * (p.w + w) + 14.0) {
            continue;
        }
        return Some(LabelSpot { x, y, angle, w });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::xml_check::check_xml;

    fn grid(n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect()
    }

    type Segment = ((f64, f64), (f64, f64));

    fn has_point(segs: &[Segment], p: (f64, f64)) -> bool {
        let near = |q: (f64, f64)| (q.0 - p.0).abs() < 1e-12 && (q.1 - p.1).abs() < 1e-12;
        segs.iter().any(|&(a, b)| near(a) || near(b))
    }

    #[test]
    fn plane_gives_straight_iso_lines() {
        let x = grid(5, 0.0, 4.0);
        let y = grid(5, 0.0, 4.0);
        let z: Vec<Vec<f64>> = y.iter().map(|&yv| x.iter().map(|&xv| xv + yv).collect()).collect();
        let segs = iso_segments(&x, &y, &z, 2.5);
        assert_eq!(segs.len(), 5);
        for &(a, b) in &segs {
            assert!(
                (a.0 + a.1 - 2.5).abs() < 1e-12 && (b.0 + b.1 - 2.5).abs() < 1e-12,
                "{a:?} {b:?}"
            );
        }
        for p in [(0.0, 2.5), (2.5, 0.0), (1.0, 1.5), (1.5, 1.0), (0.5, 2.0), (2.0, 0.5)] {
            assert!(has_point(&segs, p), "{p:?} missing in {segs:?}");
        }
        let lines = iso_lines(&x, &y, &z, 2.5);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert_eq!(l.len(), 6);
        // a single straight line from boundary to boundary, points in order along it
        let ends = [l[0], l[5]];
        assert!(ends.contains(&(0.0, 2.5)) && ends.contains(&(2.5, 0.0)), "{l:?}");
        for w in l.windows(2) {
            assert!((w[1].0 - w[0].0 + w[1].1 - w[0].1).abs() < 1e-12);
            assert!((w[1].0 - w[0].0).abs() > 0.1);
        }
        // a level above the plane's maximum crosses nothing
        assert!(iso_segments(&x, &y, &z, 9.0).is_empty());
    }

    #[test]
    fn non_uniform_grid_interpolates_on_edges() {
        let x = vec![0.0, 1.0, 3.0, 7.0];
        let y = vec![0.0, 2.0, 5.0];
        let z: Vec<Vec<f64>> = y
            .iter()
            .map(|&yv| x.iter().map(|&xv| xv + 2.0 * yv).collect())
            .collect();
        let segs = iso_segments(&x, &y, &z, 6.0);
        assert!(!segs.is_empty());
        for &(a, b) in &segs {
            assert!((a.0 + 2.0 * a.1 - 6.0).abs() < 1e-12 && (b.0 + 2.0 * b.1 - 6.0).abs() < 1e-12);
        }
        assert!(has_point(&segs, (6.0, 0.0)) && has_point(&segs, (0.0, 3.0)) && has_point(&segs, (2.0, 2.0)));
    }

    #[test]
    fn saddles_are_resolved_by_the_centre() {
        let x = vec![0.0, 1.0];
        let y = vec![0.0, 1.0];
        // high corners (0,0) and (1,1); the centre (mean 0.6) is high: the high diagonal is joined
        let z = vec![vec![1.0, 0.0], vec![0.2, 1.2]];
        let segs = iso_segments(&x, &y, &z, 0.5);
        assert_eq!(segs.len(), 2);
        // segments cut off corner (1,0) and corner (0,1)
        let cut_corner = |s: &Segment, c: (f64, f64)| {
            let m = (0.5 * (s.0.0 + s.1.0), 0.5 * (s.0.1 + s.1.1));
            (m.0 - c.0).hypot(m.1 - c.1) < 0.71
        };
        assert!(segs.iter().any(|s| cut_corner(s, (1.0, 0.0))));
        assert!(segs.iter().any(|s| cut_corner(s, (0.0, 1.0))));
        // centre low: the low diagonal is joined instead
        let z = vec![vec![0.6, 0.0], vec![0.0, 0.6]];
        let segs = iso_segments(&x, &y, &z, 0.5);
        assert_eq!(segs.len(), 2);
        assert!(segs.iter().any(|s| cut_corner(s, (0.0, 0.0))));
        assert!(segs.iter().any(|s| cut_corner(s, (1.0, 1.0))));
    }

    #[test]
    fn bump_gives_a_closed_loop() {
        let x = grid(21, -1.0, 1.0);
        let y = grid(21, -1.0, 1.0);
        let z: Vec<Vec<f64>> = y
            .iter()
            .map(|&b| x.iter().map(|&a| (-(a * a + b * b) * 4.0).exp()).collect())
            .collect();
        let lines = iso_lines(&x, &y, &z, 0.5);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert_eq!(l.first(), l.last());
        let r0 = (0.5f64.ln() / -4.0).sqrt();
        for p in l {
            assert!((p.0.hypot(p.1) - r0).abs() < 0.02, "{p:?}");
        }
    }

    #[test]
    fn nan_cells_are_skipped() {
        let x = grid(4, 0.0, 3.0);
        let y = grid(4, 0.0, 3.0);
        let mut z: Vec<Vec<f64>> = y.iter().map(|&b| x.iter().map(|&a| a + b).collect()).collect();
        z[1][1] = f64::NAN;
        z[2][3] = f64::INFINITY;
        for level in [0.5, 1.5, 2.5, 3.5, 4.5] {
            for (a, b) in iso_segments(&x, &y, &z, level) {
                assert!(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite());
            }
            let _ = iso_lines(&x, &y, &z, level);
        }
        // ragged rows and a NaN level do not panic either
        let ragged = vec![vec![1.0, 2.0, 3.0], vec![1.0]];
        assert!(iso_segments(&x, &y, &ragged, 1.5).len() <= 2);
        assert!(iso_segments(&x, &y, &z, f64::NAN).is_empty());
    }

    fn bump_plot() -> ContourPlot {
        let n = 41;
        let x: Vec<f64> = (0..n)
            .map(|i| 10f64.powf(1.0 + 3.0 * i as f64 / (n - 1) as f64))
            .collect();
        let y = x.clone();
        let z: Vec<Vec<f64>> = y
            .iter()
            .map(|&b| {
                x.iter()
                    .map(|&a| {
                        let (la, lb) = (a.log10() - 2.6, b.log10() - 2.2);
                        if la > 1.0 && lb < -0.8 {
                            f64::NAN
                        } else {
                            0.45 * (-(la * la + 1.5 * lb * lb)).exp()
                        }
                    })
                    .collect()
            })
            .collect();
        ContourPlot::new(
            "Jump height",
            "hip stiffness k_h (N/m)",
            "knee stiffness k_k (N/m)",
            "jump height h (m)",
            x,
            y,
            z,
        )
        .x_scale(Scale::Log10)
        .y_scale(Scale::Log10)
        .marker(Marker::new(10f64.powf(2.6), 10f64.powf(2.2), "optimum"))
    }

    #[test]
    fn contour_svg_is_well_formed() {
        let p = bump_plot();
        let svg = p.to_svg();
        check_xml(&svg).unwrap();
        for s in [
            "Jump height",
            "hip stiffness k_h (N/m)",
            "knee stiffness k_k (N/m)",
            "jump height h (m)",
            "infeasible",
            "optimum",
        ] {
            assert!(svg.contains(s), "{s}");
        }
        assert!(svg.contains(">100</text>") && svg.contains(">1000</text>"));
        assert!(svg.matches("<polyline").count() >= 5);
        assert!(!svg.contains("NaN") && !svg.contains("inf\""));
        // without NaN cells there is no "infeasible" key
        let mut q = bump_plot();
        for row in &mut q.z {
            for v in row.iter_mut() {
                if !v.is_finite() {
                    *v = 0.0;
                }
            }
        }
        assert!(!q.to_svg().contains("infeasible"));
    }

    #[test]
    fn log_grid_cells_are_evenly_spaced() {
        let p = bump_plot();
        let pr = p.prepare();
        let fr = &pr.frame;
        // the outer cell edges are the frame edges
        let (u0, _) = pr.ub[0].unwrap();
        let (_, u1) = pr.ub.last().unwrap().unwrap();
        assert!((fr.xmap.map_axis(u0) - fr.x0).abs() < 1e-9 && (fr.xmap.map_axis(u1) - fr.x1).abs() < 1e-9);
        let px: Vec<f64> = p.x.iter().map(|&v| fr.xmap.map(v).unwrap()).collect();
        let d0 = px[1] - px[0];
        for w in px.windows(2) {
            assert!((w[1] - w[0] - d0).abs() < 1e-9);
        }
        assert_eq!(fr.xmap.scale, Scale::Log10);
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let cases = vec![
            ContourPlot::new("empty", "x", "y", "z", vec![], vec![], vec![]),
            ContourPlot::new(
                "all nan",
                "x",
                "y",
                "z",
                vec![1.0, 2.0],
                vec![1.0, 2.0],
                vec![vec![f64::NAN; 2]; 2],
            ),
            ContourPlot::new(
                "flat",
                "x",
                "y",
                "z",
                vec![1.0, 2.0, 3.0],
                vec![1.0, 2.0],
                vec![vec![5.0; 3]; 2],
            ),
            ContourPlot::new("single", "x", "y", "z", vec![1.0], vec![1.0], vec![vec![2.0]]),
            ContourPlot::new(
                "ragged",
                "x",
                "y",
                "z",
                vec![1.0, 2.0, 3.0],
                vec![1.0, 2.0],
                vec![vec![1.0]],
            ),
            ContourPlot::new(
                "log of negatives",
                "x",
                "y",
                "z",
                vec![-1.0, 0.0],
                vec![1.0, 2.0],
                vec![vec![1.0; 2]; 2],
            )
            .x_scale(Scale::Log10),
            ContourPlot::new(
                "no levels",
                "x",
                "y",
                "",
                vec![1.0, 2.0],
                vec![1.0, 2.0],
                vec![vec![1.0, 2.0]; 2],
            )
            .levels(0),
        ];
        for p in cases {
            let svg = p.to_svg();
            check_xml(&svg).unwrap_or_else(|e| panic!("{}: {e}", p.title));
            assert!(!svg.contains("NaN"), "{}", p.title);
            if p.title == "empty" || p.title == "log of negatives" {
                assert!(svg.contains("no data"), "{}", p.title);
            }
            if p.title == "all nan" {
                assert!(svg.contains("no finite values") && svg.contains(INFEASIBLE_GREY));
            }
        }
    }

    #[test]
    fn colours() {
        assert_eq!(viridis(0.0), VIRIDIS[0]);
        assert_eq!(viridis(1.0), VIRIDIS[9]);
        assert_eq!(viridis(f64::NAN), VIRIDIS[0]);
        assert_eq!(contrasting(VIRIDIS[0]), "#ffffff");
        assert_eq!(contrasting(VIRIDIS[9]), "#1a1a1a");
    }
}
