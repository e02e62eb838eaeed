//! An animation of a jump as one self-contained HTML page: the robot as a stick figure, the torso
//! height over time, a scrubber, play/pause and a playback speed.
//!
//! [`animation_html`] writes a single file that needs nothing else: no network, no external
//! scripts, styles or fonts (a Content-Security-Policy forbids loading anything). The frames are
//! embedded as JSON in `<script type="application/json" id="data">`, escaped so that text such as
//! `</script>` in a title cannot end the element.
//!
//! The page shows
//! * `<canvas id="robot">`: every link as a thick rounded line (one colour per link, named in the
//!   legend), joints as dots, feet as rings (filled while within a few mm of the ground), the
//!   ground line at z = 0 with hatching, a scale bar, and the time, frame and phase in the top left
//!   corner. The world scale is fixed from the bounding box of all frames (equal aspect ratio), so
//!   the view does not jump;
//! * `<canvas id="trace">`: torso height over time on the phase bands, the standing height as a
//!   dashed line, the events as vertical markers, and a cursor at the current time (click or drag
//!   on it to seek);
//! * `<input type="range" id="scrubber">` over frame indices, `<button id="play">`,
//!   `<select id="speed">` (0.1×, 0.25×, 1× real time; default 1×) and `<span id="readout">` with
//!   time (ms), torso height (m) and phase. Keyboard: space plays/pauses, the arrow keys step one
//!   frame, Home/End jump to the first/last frame.
//!
//! Hooks for tests:
//! * `window.pamkitAnimation = { frameCount, currentFrame(), setFrame(i), drawnSegments() }`;
//! * on `<body>`: `data-ready="1"` after the first draw; after every draw of the robot
//!   `data-frame` (index), `data-segments` (segments drawn) and `data-checksum` (a hash of the drawn
//!   geometry in canvas pixels); `data-errors` collects script errors, failed loads, CSP
//!   violations and `console.error` calls (empty when all is well); `data-playing` is `1` or `0`;
//! * the URL hash, read at start-up, parameters joined by `&`:
//!   `#frame=K` shows frame K (`last` for the last one) through `pamkitAnimation.setFrame`,
//!   `#speed=0.25` selects a speed, and, after the `load` event, `#scrub=K` sets the scrubber's
//!   value to K and dispatches an `input` event on it (the real handler), `#keys=ArrowRight,Space`
//!   dispatches those `keydown` events on the body (`Space` for the space bar). When the hash is
//!   not empty, `data-pixels` (sum of all bytes of the robot canvas) and `data-hooks="done"` are
//!   set once these have run.

use serde_json::{Value, json};

/// One frame of an [`Animation`].
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationFrame {
    /// Simulation time (s).
    pub time: f64,
    /// Every link as a segment `[(x0, z0), (x1, z1)]` in the x–z plane (m), z up; in the order of
    /// [`Animation::link_names`]. Segments with a non-finite coordinate are not drawn.
    pub segments: Vec<[(f64, f64); 2]>,
    /// Torso height (m), the quantity of the height trace.
    pub torso_height: f64,
    /// Contact phase: `"double_support"`, `"left_support"`, `"right_support"` or `"flight"` (other
    /// text is shown as is, in grey).
    pub phase: String,
}

/// A recorded motion to be shown by [`animation_html`].
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    /// Page title and heading.
    pub title: String,
    /// Names of the links, one per segment of a frame (legend and colours).
    pub link_names: Vec<String>,
    /// The frames, by increasing time.
    pub frames: Vec<AnimationFrame>,
    /// Events as `(time in s, label)`, e.g. `(0.183, "liftoff")`; vertical markers on the trace.
    pub events: Vec<(f64, String)>,
    /// Torso height when standing (m), a dashed reference line on the height trace.
    pub standing_height: f64,
}

/// The animation as one self-contained HTML page (see the module documentation).
pub fn animation_html(a: &Animation) -> String {
    let title = html_escape(&a.title);
    let data = script_json(&animation_json(a));
    let mut html = String::with_capacity(PAGE_HEAD.len() + PAGE_SCRIPT.len() + data.len() + 4096);
    html.push_str(PAGE_HEAD);
    html.push_str(&title);
    html.push_str(PAGE_STYLE);
    html.push_str(&title);
    html.push_str(PAGE_BODY);
    html.push_str(&data);
    html.push_str(PAGE_SCRIPT);
    html
}

/// `x` rounded to `1/scale` as a JSON number; `null` when not finite.
fn rounded(x: f64, scale: f64) -> Value {
    if !x.is_finite() {
        Value::Null
    } else if x.abs() * scale < 1e15 {
        json!((x * scale).round() / scale)
    } else {
        json!(x)
    }
}

/// The data of the page: columns of time, torso height and phase, and per frame the segment
/// endpoints flattened to `[x0, z0, x1, z1, ...]` (positions to 10 µm, times to 1 µs).
fn animation_json(a: &Animation) -> Value {
    let (pos, time) = (1e5, 1e6);
    let seg: Vec<Value> = a
        .frames
        .iter()
        .map(|f| {
            let flat: Vec<Value> = f
                .segments
                .iter()
                .flat_map(|[(x0, z0), (x1, z1)]| [*x0, *z0, *x1, *z1])
                .map(|v| rounded(v, pos))
                .collect();
            Value::Array(flat)
        })
        .collect();
    json!({
        "title": a.title,
        "links": a.link_names,
        "standing": rounded(a.standing_height, pos),
        "t": a.frames.iter().map(|f| rounded(f.time, time)).collect::<Vec<_>>(),
        "h": a.frames.iter().map(|f| rounded(f.torso_height, pos)).collect::<Vec<_>>(),
        "phase": a.frames.iter().map(|f| f.phase.as_str()).collect::<Vec<_>>(),
        "seg": seg,
        "events": a.events.iter().map(|(t, label)| json!([rounded(*t, time), label])).collect::<Vec<_>>(),
    })
}

/// JSON text that is safe inside a `<script>` element: `<`, `>` and `&` (which JSON has only
/// inside strings) become `\u` escapes, as do U+2028/U+2029.
fn script_json(v: &Value) -> String {
    let s = v.to_string();
    let mut o = String::with_capacity(s.len() + 16);
    for c in s.chars() {
        match c {
            '<' => o.push_str("\\u003c"),
            '>' => o.push_str("\\u003e"),
            '&' => o.push_str("\\u0026"),
            '\u{2028}' => o.push_str("\\u2028"),
            '\u{2029}' => o.push_str("\\u2029"),
            c => o.push(c),
        }
    }
    o
}

/// Text for HTML element content (the title): the SVG writer's XML escaping (`&apos;` is
/// valid HTML5 too); line breaks become spaces.
fn html_escape(s: &str) -> String {
    crate::svg::esc(s)
}

/// From the doctype to the opening of `<title>`.
const PAGE_HEAD: &str = r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:">
<meta name="generator" content="pamkit">
<link rel="icon" href="data:,">
<title>"#;

/// From `</title>` to the opening of the heading.
const PAGE_STYLE: &str = r#"</title>
<style>
:root {
  color-scheme: light;
  --fg: #1f2937; --muted: #6b7280; --line: #e5e7eb; --bg: #f3f4f6; --panel: #ffffff; --accent: #2563eb;
  --font: system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", "DejaVu Sans", Arial, sans-serif;
}
* { box-sizing: border-box; }
html, body { height: 100%; margin: 0; }
body {
  display: flex; flex-direction: column; gap: 8px; padding: 10px 14px 12px;
  background: var(--bg); color: var(--fg); font: 14px/1.35 var(--font);
}
header { display: flex; align-items: baseline; gap: 6px 18px; flex-wrap: wrap; }
h1 { font-size: 17px; font-weight: 650; margin: 0; }
.keys { display: flex; flex-wrap: wrap; gap: 3px 12px; font-size: 12.5px; color: var(--muted); }
.key { display: inline-flex; align-items: center; gap: 5px; white-space: nowrap; }
.key i { display: inline-block; width: 16px; height: 5px; border-radius: 3px; }
.key i.band { height: 10px; width: 12px; border-radius: 2px; opacity: 0.45; }
.panel { position: relative; background: var(--panel); border: 1px solid var(--line); border-radius: 8px; overflow: hidden; }
.panel canvas { position: absolute; inset: 0; width: 100%; height: 100%; display: block; }
#stage { flex: 1 1 auto; min-height: 220px; }
#tracebox { flex: none; height: 172px; cursor: crosshair; touch-action: none; }
.controls { display: flex; align-items: center; gap: 8px 12px; flex-wrap: wrap; }
#scrubber { flex: 1 1 200px; min-width: 120px; accent-color: var(--accent); margin: 0; }
#play {
  display: inline-flex; align-items: center; justify-content: center; gap: 6px; min-width: 86px;
  font: 600 14px var(--font); color: #fff; background: var(--accent); border: 1px solid #1d4ed8;
  border-radius: 6px; padding: 5px 12px; cursor: pointer;
}
#play:hover { background: #1d4ed8; }
#play:disabled { opacity: 0.5; cursor: default; }
#play svg { width: 12px; height: 12px; fill: currentColor; }
label { color: var(--muted); font-size: 13px; }
select { font: 13px var(--font); color: var(--fg); padding: 3px 4px; border: 1px solid #d1d5db; border-radius: 6px; background: #fff; }
#readout { font-variant-numeric: tabular-nums; white-space: pre; min-width: 21em; font-size: 13.5px; }
:focus-visible { outline: 2px solid #93c5fd; outline-offset: 2px; }
.tracehead { display: flex; align-items: baseline; gap: 4px 16px; flex-wrap: wrap; font-size: 12.5px; color: var(--muted); margin-bottom: -4px; }
.tracehead b { color: var(--fg); font-weight: 600; }
</style>
</head>
<body data-errors="" data-ready="0">
<script>
(() => {
  'use strict';
  const errors = [];
  const note = (m) => {
    errors.push(String(m));
    if (document.body) document.body.dataset.errors = errors.join(' | ').slice(0, 4000);
  };
  window.onerror = (msg, src, line, col) => { note(msg + ' (line ' + line + ':' + col + ')'); };
  window.addEventListener('error', (e) => {
    if (e.target && e.target !== window) note('failed to load ' + (e.target.src || e.target.href || e.target.tagName));
  }, true);
  window.addEventListener('unhandledrejection', (e) => { note('unhandled rejection: ' + (e.reason && e.reason.message || e.reason)); });
  document.addEventListener('securitypolicyviolation', (e) => { note('blocked by CSP: ' + e.blockedURI); });
  const consoleError = console.error.bind(console);
  console.error = (...args) => { note('console.error: ' + args.join(' ')); consoleError(...args); };
})();
</script>
<header><h1>"#;

/// From `</h1>` to the opening of the data element.
const PAGE_BODY: &str = r#"</h1><div class="keys" id="legend"></div></header>
<div class="panel" id="stage"><canvas id="robot" aria-label="stick figure of the robot"></canvas></div>
<div class="controls">
  <button id="play" type="button" aria-label="Play"><svg viewBox="0 0 12 12" aria-hidden="true"><path id="play-icon" d="M2 1 L11 6 L2 11 Z"></path></svg><span id="play-text">Play</span></button>
  <input type="range" id="scrubber" min="0" max="0" step="1" value="0" aria-label="frame">
  <label>speed <select id="speed"><option value="0.1">0.1×</option><option value="0.25">0.25×</option><option value="1" selected>1×</option></select></label>
  <span id="readout"></span>
</div>
<div class="tracehead"><b>Torso height (m) over time (ms)</b><span class="keys" id="phases"></span></div>
<div class="panel" id="tracebox"><canvas id="trace" aria-label="torso height over time"></canvas></div>
<script type="application/json" id="data">"#;

/// From `</script>` of the data to the end of the page.
const PAGE_SCRIPT: &str = r##"</script>
<script>
(() => {
  'use strict';
  const $ = (id) => document.getElementById(id);
  const body = document.body;
  const D = JSON.parse($('data').textContent);
  const T = D.t, HT = D.h, PH = D.phase, SEG = D.seg, EV = D.events || [], LINKS = D.links || [];
  const N = T.length;
  const STANDING = D.standing;
  const robot = $('robot'), trace = $('trace'), scrubber = $('scrubber');
  const playBtn = $('play'), speedSel = $('speed'), readout = $('readout');
  const rctx = robot.getContext('2d'), tctx = trace.getContext('2d');
  const FONT = getComputedStyle(document.documentElement).getPropertyValue('--font').trim() || 'sans-serif';
  // Okabe-Ito, as in pamkit's SVG figures; black and yellow last.
  const PALETTE = ['#0072B2', '#D55E00', '#009E73', '#E69F00', '#CC79A7', '#56B4E9', '#000000', '#F0E442'];
  const PHASES = { double_support: '#4c78a8', left_support: '#3f8f3a', right_support: '#8e5b9a', flight: '#d9731a' };
  const INK = '#1f2937', MUTED = '#6b7280';

  const fin = (v) => typeof v === 'number' && isFinite(v);
  const clamp = (v, a, b) => Math.max(a, Math.min(b, v));
  const phaseColor = (p) => PHASES[p] || '#9aa0a6';
  const phaseLabel = (p) => (typeof p === 'string' && p ? p.replace(/_/g, ' ') : '\u2014');
  const linkColor = (i) => PALETTE[i % PALETTE.length];
  const linkName = (i) => (typeof LINKS[i] === 'string' ? LINKS[i] : 'link ' + (i + 1));
  const segsOf = (i) => (Array.isArray(SEG[i]) ? SEG[i] : []);
  const fmtMs = (t) => (fin(t) ? (t * 1000).toFixed(1) : '\u2014');
  const fmtM = (h) => (fin(h) ? h.toFixed(3) : '\u2014');

  // ---- fixed world box over all frames (ground z = 0 included) ----
  let wx0 = Infinity, wx1 = -Infinity, wz0 = 0, wz1 = 0, nseg = 0;
  for (let i = 0; i < N; i++) {
    const s = segsOf(i);
    nseg = Math.max(nseg, Math.floor(s.length / 4));
    for (let k = 0; k + 1 < s.length; k += 2) {
      if (fin(s[k]) && fin(s[k + 1])) {
        wx0 = Math.min(wx0, s[k]); wx1 = Math.max(wx1, s[k]);
        wz0 = Math.min(wz0, s[k + 1]); wz1 = Math.max(wz1, s[k + 1]);
      }
    }
  }
  if (!(wx1 >= wx0)) { wx0 = -0.5; wx1 = 0.5; wz1 = 1; }
  const SPAN = Math.max(wx1 - wx0, wz1 - wz0, 1e-3);
  const WORLD = { x0: wx0 - 0.08 * SPAN, x1: wx1 + 0.08 * SPAN, z0: wz0, z1: wz1 + 0.06 * SPAN };
  const CONTACT = Math.max(1e-3, 0.01 * SPAN);
  const MERGE = 1e-3 * SPAN;

  let tA = Infinity, tB = -Infinity;
  for (const t of T) if (fin(t)) { tA = Math.min(tA, t); tB = Math.max(tB, t); }
  if (!(tB >= tA)) { tA = 0; tB = 1; }
  if (tB - tA < 1e-9) { tA -= 1e-3; tB += 1e-3; }
  let hA = Infinity, hB = -Infinity;
  for (const h of HT.concat([STANDING])) if (fin(h)) { hA = Math.min(hA, h); hB = Math.max(hB, h); }
  if (!(hB >= hA)) { hA = 0; hB = 1; }
  if (hB - hA < 1e-6) { hA -= 0.05; hB += 0.05; }
  { const p = 0.1 * (hB - hA); hA -= p; hB += p; }

  // ---- state ----
  let cur = 0, playing = false, drawn = 0, raf = 0, playT0 = 0, playWall = 0, simT = 0;
  const view = { r: { w: 1, h: 1 }, t: { w: 1, h: 1 } };
  let traceGeom = { L: 0, pw: 1 };

  // ---- helpers ----
  function fit(canvas, ctx, v) {
    const dpr = window.devicePixelRatio || 1;
    const rect = canvas.getBoundingClientRect();
    v.w = Math.max(1, rect.width); v.h = Math.max(1, rect.height);
    const bw = Math.max(1, Math.round(v.w * dpr)), bh = Math.max(1, Math.round(v.h * dpr));
    if (canvas.width !== bw) canvas.width = bw;
    if (canvas.height !== bh) canvas.height = bh;
    ctx.setTransform(bw / v.w, 0, 0, bh / v.h, 0, 0);
  }
  function niceStep(x) {
    const e = Math.pow(10, Math.floor(Math.log10(x)));
    const f = x / e;
    return (f >= 5 ? 5 : f >= 2 ? 2 : 1) * e;
  }
  function ticks(a, b, n) {
    const step = niceStep((b - a) / Math.max(1, n));
    const dec = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    const out = [];
    for (let v = Math.ceil(a / step - 1e-9) * step; v <= b + step * 1e-9; v += step) out.push([v, Math.abs(v) < step * 1e-9 ? (0).toFixed(dec) : v.toFixed(dec)]);
    return out;
  }
  function roundRect(ctx, x, y, w, h, r) {
    ctx.beginPath();
    ctx.moveTo(x + r, y);
    ctx.arcTo(x + w, y, x + w, y + h, r); ctx.arcTo(x + w, y + h, x, y + h, r);
    ctx.arcTo(x, y + h, x, y, r); ctx.arcTo(x, y, x + w, y, r);
    ctx.closePath();
  }
  function frameAt(t) {
    let lo = 0, hi = N - 1;
    if (!(t >= T[0])) return 0;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (T[mid] <= t) lo = mid; else hi = mid - 1; }
    return lo;
  }
  // Joints are the merged segment endpoints; free ends in the lower part of the figure are feet.
  function analyse(i) {
    const s = segsOf(i), segs = [], pts = [];
    const add = (x, z) => {
      for (const p of pts) if (Math.abs(p.x - x) <= MERGE && Math.abs(p.z - z) <= MERGE) { p.deg++; return; }
      pts.push({ x, z, deg: 1 });
    };
    for (let k = 0; 4 * k + 3 < s.length; k++) {
      const q = s.slice(4 * k, 4 * k + 4);
      if (q.every(fin)) { segs.push({ k, q }); add(q[0], q[1]); add(q[2], q[3]); }
    }
    let zlo = Infinity, zhi = -Infinity;
    for (const p of pts) { zlo = Math.min(zlo, p.z); zhi = Math.max(zhi, p.z); }
    const feet = pts.filter((p) => p.deg === 1 && p.z <= zlo + 0.3 * (zhi - zlo) + 1e-9);
    return { segs, pts, feet };
  }

  // ---- robot ----
  function drawRobot() {
    const ctx = rctx, W = view.r.w, H = view.r.h;
    const top = 64, bottom = 30, side = 24;
    const s = Math.min(Math.max(10, W - 2 * side) / (WORLD.x1 - WORLD.x0), Math.max(10, H - top - bottom) / (WORLD.z1 - WORLD.z0));
    const ox = W / 2 - s * (WORLD.x0 + WORLD.x1) / 2, oy = H - bottom + s * WORLD.z0;
    const X = (x) => ox + s * x, Y = (z) => oy - s * z;
    let hash = 0x811c9dc5;
    const mix = (v) => { v = Math.round(v * 10) | 0; for (let b = 0; b < 4; b++) { hash ^= (v >>> (8 * b)) & 255; hash = Math.imul(hash, 16777619) >>> 0; } };

    ctx.clearRect(0, 0, W, H);
    // ground with hatching
    const gy = Math.round(Y(0)) + 0.5;
    ctx.save();
    ctx.fillStyle = '#f4f1ea';
    ctx.fillRect(0, gy, W, H - gy);
    ctx.beginPath(); ctx.rect(0, gy, W, 16); ctx.clip();
    ctx.strokeStyle = '#a8a29e'; ctx.lineWidth = 1;
    ctx.beginPath();
    for (let x = -20; x < W + 20; x += 9) { ctx.moveTo(x, gy); ctx.lineTo(x - 12, gy + 12); }
    ctx.stroke();
    ctx.restore();
    ctx.strokeStyle = '#57534e'; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(0, gy); ctx.lineTo(W, gy); ctx.stroke();

    // scale bar, top right
    const len = niceStep((0.16 * W) / s), lp = len * s;
    const sx = W - 18 - lp, sy = 26;
    ctx.strokeStyle = MUTED; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(sx, sy - 4); ctx.lineTo(sx, sy + 4); ctx.moveTo(sx, sy); ctx.lineTo(sx + lp, sy);
    ctx.moveTo(sx + lp, sy - 4); ctx.lineTo(sx + lp, sy + 4); ctx.stroke();
    ctx.fillStyle = MUTED; ctx.font = '12px ' + FONT; ctx.textAlign = 'center'; ctx.textBaseline = 'bottom';
    const lab = len >= 1 ? +len.toPrecision(3) + ' m' : len >= 0.01 ? +(len * 100).toPrecision(3) + ' cm' : +(len * 1000).toPrecision(3) + ' mm';
    ctx.fillText(lab, sx + lp / 2, sy - 6);

    drawn = 0;
    if (N > 0) {
      const f = analyse(cur);
      const lw = clamp(s * 0.028, 4, 14);
      // soft shadows of the feet on the ground
      for (const p of f.feet) {
        const a = 0.28 * clamp(1 - p.z / (0.35 * SPAN), 0, 1);
        if (a <= 0) continue;
        ctx.fillStyle = 'rgba(0,0,0,' + a.toFixed(3) + ')';
        ctx.beginPath(); ctx.ellipse(X(p.x), gy, lw * 1.3, lw * 0.32, 0, 0, 2 * Math.PI); ctx.fill();
      }
      ctx.lineCap = 'round'; ctx.lineJoin = 'round';
      for (const g of f.segs) {
        const [x0, z0, x1, z1] = g.q;
        ctx.beginPath(); ctx.moveTo(X(x0), Y(z0)); ctx.lineTo(X(x1), Y(z1));
        ctx.strokeStyle = 'rgba(255,255,255,0.95)'; ctx.lineWidth = lw + 4; ctx.stroke();
        ctx.strokeStyle = linkColor(g.k); ctx.lineWidth = lw; ctx.stroke();
        mix(X(x0)); mix(Y(z0)); mix(X(x1)); mix(Y(z1)); mix(g.k);
        drawn++;
      }
      const feet = new Set(f.feet);
      for (const p of f.pts) {
        if (feet.has(p)) continue;
        ctx.beginPath(); ctx.arc(X(p.x), Y(p.z), Math.max(2.5, lw * 0.4), 0, 2 * Math.PI);
        ctx.fillStyle = '#ffffff'; ctx.fill(); ctx.strokeStyle = INK; ctx.lineWidth = 1.5; ctx.stroke();
      }
      for (const p of f.feet) {
        const contact = p.z <= CONTACT;
        ctx.beginPath(); ctx.arc(X(p.x), Y(p.z), Math.max(3, lw * 0.45), 0, 2 * Math.PI);
        ctx.fillStyle = contact ? INK : '#ffffff'; ctx.fill();
        ctx.strokeStyle = INK; ctx.lineWidth = 2; ctx.stroke();
        mix(X(p.x)); mix(Y(p.z)); mix(contact ? 1 : 0);
      }
    }

    // time, frame and phase, top left
    ctx.textAlign = 'left'; ctx.textBaseline = 'alphabetic';
    ctx.fillStyle = INK; ctx.font = '600 16px ' + FONT;
    const tt = N > 0 ? 't = ' + fmtMs(T[cur]) + ' ms' : 'no frames';
    ctx.fillText(tt, 14, 25);
    if (N > 0) {
      const tw = ctx.measureText(tt).width;
      ctx.fillStyle = MUTED; ctx.font = '12px ' + FONT;
      ctx.fillText('frame ' + (cur + 1) + ' / ' + N, 14 + tw + 10, 25);
      const label = phaseLabel(PH[cur]);
      ctx.font = '600 12px ' + FONT;
      const pw = ctx.measureText(label).width + 18;
      roundRect(ctx, 14, 33, pw, 20, 10);
      ctx.fillStyle = phaseColor(PH[cur]); ctx.fill();
      ctx.fillStyle = '#ffffff'; ctx.textBaseline = 'middle';
      ctx.fillText(label, 23, 43.5);
    }

    mix(cur);
    body.dataset.frame = String(cur);
    body.dataset.segments = String(drawn);
    body.dataset.checksum = hash.toString(16).padStart(8, '0');
  }

  // ---- trace ----
  function drawTrace() {
    const ctx = tctx, W = view.t.w, H = view.t.h;
    const L = 52, R = 14, TOP = 32, B = 24;
    const pw = Math.max(10, W - L - R), ph = Math.max(10, H - TOP - B);
    const X = (t) => L + ((t - tA) / (tB - tA)) * pw, Y = (h) => TOP + ((hB - h) / (hB - hA)) * ph;
    ctx.clearRect(0, 0, W, H);
    ctx.save();
    ctx.beginPath(); ctx.rect(L, TOP, pw, ph); ctx.clip();
    // phase bands
    for (let i = 0; i < N;) {
      let j = i;
      while (j + 1 < N && PH[j + 1] === PH[i]) j++;
      const xa = fin(T[i]) ? X(T[i]) : L, xb = j + 1 < N && fin(T[j + 1]) ? X(T[j + 1]) : L + pw;
      ctx.globalAlpha = 0.13; ctx.fillStyle = phaseColor(PH[i]); ctx.fillRect(xa, TOP, xb - xa, ph);
      i = j + 1;
    }
    ctx.globalAlpha = 1;
    // grid
    const yt = ticks(hA, hB, Math.max(2, Math.floor(ph / 34)));
    const xt = ticks(tA * 1000, tB * 1000, Math.max(2, Math.floor(pw / 90)));
    ctx.strokeStyle = 'rgba(31,41,55,0.08)'; ctx.lineWidth = 1;
    ctx.beginPath();
    for (const [v] of yt) { const y = Math.round(Y(v)) + 0.5; ctx.moveTo(L, y); ctx.lineTo(L + pw, y); }
    for (const [v] of xt) { const x = Math.round(X(v / 1000)) + 0.5; ctx.moveTo(x, TOP); ctx.lineTo(x, TOP + ph); }
    ctx.stroke();
    // standing height
    if (fin(STANDING)) {
      const y = Y(STANDING);
      ctx.setLineDash([6, 4]); ctx.strokeStyle = '#57534e'; ctx.lineWidth = 1.3;
      ctx.beginPath(); ctx.moveTo(L, y); ctx.lineTo(L + pw, y); ctx.stroke(); ctx.setLineDash([]);
      // label in the corner (right or left end, above or below the line) that the curve leaves free
      const text = 'standing ' + fmtM(STANDING) + ' m';
      ctx.font = '11px ' + FONT;
      const tw = ctx.measureText(text).width;
      // the curve's y in every pixel column, to find a place for the label that it leaves free
      const col = new Float64Array(Math.ceil(W) + 1).fill(NaN);
      for (let i = 0; i + 1 < N; i++) {
        if (![T[i], HT[i], T[i + 1], HT[i + 1]].every(fin)) continue;
        const xa = X(T[i]), xb = X(T[i + 1]), ya = Y(HT[i]), yb = Y(HT[i + 1]);
        for (let c = Math.max(0, Math.floor(Math.min(xa, xb))); c <= Math.min(W, Math.ceil(Math.max(xa, xb))); c++) {
          const u = xb === xa ? 0 : clamp((c - xa) / (xb - xa), 0, 1);
          col[c] = ya + u * (yb - ya);
        }
      }
      const hits = (bx, by) => {
        let n = 0;
        for (let c = Math.max(0, Math.floor(bx - 4)); c <= Math.min(W, bx + tw + 4); c++) if (col[c] >= by - 3 && col[c] <= by + 17) n++;
        return n;
      };
      let best = [L + pw - 6 - tw, y - 16], bestHits = Infinity;
      for (let bx = L + pw - 6 - tw; bx >= L + 6; bx -= 12) {
        for (const by of [y - 16, y + 2]) {
          if (by < TOP + 1 || by + 14 > TOP + ph - 1) continue;
          const n = hits(bx, by);
          if (n < bestHits) { best = [bx, by]; bestHits = n; }
        }
        if (bestHits === 0) break;
      }
      ctx.fillStyle = 'rgba(255,255,255,0.75)';
      ctx.fillRect(best[0] - 3, best[1], tw + 6, 14);
      ctx.fillStyle = '#57534e'; ctx.textAlign = 'left'; ctx.textBaseline = 'middle';
      ctx.fillText(text, best[0], best[1] + 7.5);
    }
    // events
    ctx.strokeStyle = 'rgba(31,41,55,0.55)'; ctx.lineWidth = 1;
    for (const ev of EV) {
      if (!fin(ev[0]) || ev[0] < tA || ev[0] > tB) continue;
      const x = Math.round(X(ev[0])) + 0.5;
      ctx.beginPath(); ctx.moveTo(x, TOP); ctx.lineTo(x, TOP + ph); ctx.stroke();
    }
    // torso height
    ctx.strokeStyle = INK; ctx.lineWidth = 2; ctx.lineJoin = 'round';
    ctx.beginPath();
    let pen = false;
    for (let i = 0; i < N; i++) {
      if (!fin(T[i]) || !fin(HT[i])) { pen = false; continue; }
      if (pen) ctx.lineTo(X(T[i]), Y(HT[i])); else ctx.moveTo(X(T[i]), Y(HT[i]));
      pen = true;
    }
    ctx.stroke();
    ctx.restore();
    // frame and ticks
    ctx.strokeStyle = '#d1d5db'; ctx.lineWidth = 1;
    ctx.strokeRect(L + 0.5, TOP + 0.5, pw - 1, ph - 1);
    ctx.fillStyle = MUTED; ctx.font = '11px ' + FONT;
    ctx.textAlign = 'right'; ctx.textBaseline = 'middle';
    for (const [v, s] of yt) ctx.fillText(s, L - 6, Y(v));
    ctx.textAlign = 'center'; ctx.textBaseline = 'top';
    for (const [v, s] of xt) {
      const hw = ctx.measureText(s).width / 2;
      ctx.fillText(s, clamp(X(v / 1000), hw + 2, W - hw - 2), TOP + ph + 5);
    }
    // event labels above the plot, in two rows when they would overlap
    ctx.fillStyle = INK; ctx.font = '11px ' + FONT; ctx.textBaseline = 'alphabetic';
    const rowEnd = [-Infinity, -Infinity];
    for (const ev of EV) {
      if (!fin(ev[0]) || ev[0] < tA || ev[0] > tB) continue;
      const text = String(ev[1]), w = ctx.measureText(text).width;
      const x = clamp(X(ev[0]), L + w / 2, W - 4 - w / 2);
      const row = x - w / 2 >= rowEnd[0] + 6 ? 0 : x - w / 2 >= rowEnd[1] + 6 ? 1 : 0;
      rowEnd[row] = x + w / 2;
      ctx.textAlign = 'center';
      ctx.fillText(text, x, row === 0 ? TOP - 5 : TOP - 18);
    }
    // cursor
    if (N > 0 && fin(T[cur])) {
      const x = Math.round(X(T[cur])) + 0.5;
      ctx.strokeStyle = '#dc2626'; ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.moveTo(x, TOP); ctx.lineTo(x, TOP + ph); ctx.stroke();
      if (fin(HT[cur])) {
        ctx.beginPath(); ctx.arc(x, Y(HT[cur]), 4.5, 0, 2 * Math.PI);
        ctx.fillStyle = '#dc2626'; ctx.fill(); ctx.strokeStyle = '#ffffff'; ctx.lineWidth = 1.5; ctx.stroke();
      }
    }
    traceGeom = { L, pw };
  }

  // ---- frame display and playback ----
  function show(i) {
    cur = N > 0 ? clamp(Math.round(i) || 0, 0, N - 1) : 0;
    scrubber.value = String(cur);
    drawRobot();
    drawTrace();
    readout.textContent = N > 0
      ? 't = ' + fmtMs(T[cur]).padStart(5, '\u2007') + ' ms   torso ' + fmtM(HT[cur]) + ' m   ' + phaseLabel(PH[cur])
      : 'no frames';
  }
  function speed() { const v = parseFloat(speedSel.value); return v > 0 ? v : 1; }
  function setPlaying(p) {
    playing = p;
    playBtn.setAttribute('aria-label', p ? 'Pause' : 'Play');
    $('play-text').textContent = p ? 'Pause' : 'Play';
    $('play-icon').setAttribute('d', p ? 'M2 1 H5 V11 H2 Z M7 1 H10 V11 H7 Z' : 'M2 1 L11 6 L2 11 Z');
    body.dataset.playing = p ? '1' : '0';
  }
  function tick(now) {
    if (!playing) return;
    simT = Math.max(playT0, playT0 + ((now - playWall) / 1000) * speed());
    if (simT >= T[N - 1]) { show(N - 1); pause(); return; }
    const i = frameAt(simT);
    if (i !== cur) show(i);
    raf = requestAnimationFrame(tick);
  }
  function play() {
    if (N < 2 || playing) return;
    if (cur >= N - 1) show(0);
    playT0 = simT = fin(T[cur]) ? T[cur] : 0;
    playWall = performance.now();
    setPlaying(true);
    raf = requestAnimationFrame(tick);
  }
  function pause() {
    if (raf) cancelAnimationFrame(raf);
    raf = 0;
    setPlaying(false);
  }
  function toggle() { if (playing) pause(); else play(); }
  function step(d) { pause(); show(cur + d); }

  // ---- layout ----
  function layout() {
    fit(robot, rctx, view.r);
    fit(trace, tctx, view.t);
    show(cur);
  }
  let resizeQueued = false;
  window.addEventListener('resize', () => {
    if (resizeQueued) return;
    resizeQueued = true;
    requestAnimationFrame(() => { resizeQueued = false; layout(); });
  });

  // ---- legends ----
  const keyItem = (color, text, band) => {
    const span = document.createElement('span');
    span.className = 'key';
    const sw = document.createElement('i');
    if (band) sw.className = 'band';
    sw.style.background = color;
    span.append(sw, document.createTextNode(text));
    return span;
  };
  const legend = $('legend');
  for (let i = 0; i < Math.max(nseg, LINKS.length); i++) legend.append(keyItem(linkColor(i), linkName(i), false));
  const seen = [];
  for (const p of PH) if (!seen.includes(p)) seen.push(p);
  for (const p of seen) $('phases').append(keyItem(phaseColor(p), phaseLabel(p), true));

  // ---- controls ----
  scrubber.max = String(Math.max(0, N - 1));
  scrubber.disabled = N < 2;
  playBtn.disabled = N < 2;
  scrubber.addEventListener('input', () => { pause(); show(parseInt(scrubber.value, 10)); });
  playBtn.addEventListener('click', toggle);
  speedSel.addEventListener('change', () => {
    if (playing) { playT0 = simT; playWall = performance.now(); }
    speedSel.blur();
  });
  let seeking = false;
  const seek = (e) => {
    if (N === 0) return;
    const r = trace.getBoundingClientRect();
    const t = tA + ((e.clientX - r.left - traceGeom.L) / traceGeom.pw) * (tB - tA);
    const i = frameAt(t);
    pause();
    show(i + 1 < N && t - T[i] > T[i + 1] - t ? i + 1 : i);
  };
  trace.addEventListener('pointerdown', (e) => { seeking = true; trace.setPointerCapture(e.pointerId); seek(e); });
  trace.addEventListener('pointermove', (e) => { if (seeking) seek(e); });
  trace.addEventListener('pointerup', () => { seeking = false; });
  trace.addEventListener('pointercancel', () => { seeking = false; });
  document.addEventListener('keydown', (e) => {
    const tag = e.target && e.target.tagName;
    if (tag === 'SELECT' || e.altKey || e.ctrlKey || e.metaKey) return;
    if (e.key === ' ' || e.code === 'Space') { e.preventDefault(); if (!e.repeat) toggle(); }
    else if (e.key === 'ArrowRight' || e.key === 'ArrowUp') { e.preventDefault(); step(1); }
    else if (e.key === 'ArrowLeft' || e.key === 'ArrowDown') { e.preventDefault(); step(-1); }
    else if (e.key === 'Home') { e.preventDefault(); step(-N); }
    else if (e.key === 'End') { e.preventDefault(); step(N); }
  });
  document.addEventListener('keyup', (e) => {
    if ((e.key === ' ' || e.code === 'Space') && e.target && e.target.tagName === 'BUTTON') e.preventDefault();
  });

  // ---- API for tests, first draw, URL hash hooks ----
  window.pamkitAnimation = {
    frameCount: N,
    currentFrame: () => cur,
    setFrame: (i) => { pause(); show(i); return cur; },
    drawnSegments: () => drawn,
  };
  const hash = new URLSearchParams(location.hash.replace(/^#/, ''));
  if (hash.has('speed')) {
    for (const o of speedSel.options) if (parseFloat(o.value) === parseFloat(hash.get('speed'))) speedSel.value = o.value;
  }
  const frameArg = (v) => (v === 'last' ? N - 1 : parseInt(v, 10));
  setPlaying(false);
  layout();
  if (hash.has('frame')) window.pamkitAnimation.setFrame(frameArg(hash.get('frame')));
  body.dataset.frameCount = String(N);
  body.dataset.ready = '1';

  const afterLoad = () => {
    if (hash.has('scrub')) {
      scrubber.value = String(frameArg(hash.get('scrub')));
      scrubber.dispatchEvent(new Event('input', { bubbles: true }));
    }
    if (hash.has('keys')) {
      for (const k of hash.get('keys').split(',')) {
        const key = k === 'Space' ? ' ' : k;
        const code = k === 'Space' ? 'Space' : k;
        body.dispatchEvent(new KeyboardEvent('keydown', { key, code, bubbles: true, cancelable: true }));
      }
    }
    if (location.hash.length > 1) {
      let sum = 0;
      const px = rctx.getImageData(0, 0, robot.width, robot.height).data;
      for (let k = 0; k < px.length; k++) sum += px[k];
      body.dataset.pixels = String(sum);
      body.dataset.hooks = 'done';
    }
  };
  if (document.readyState === 'complete') afterLoad(); else window.addEventListener('load', afterLoad);
})();
</script>
</body>
</html>
"##;

#[cfg(test)]
mod tests {
    use super::*;

    /// A planar two-legged robot crouching, jumping and landing (torso, two thighs, two shanks, two
    /// feet), with the phases and events that go with it.
    pub(super) fn jump_animation(title: &str) -> Animation {
        let (thigh, shank, torso, foot) = (0.2, 0.2, 0.3, 0.07);
        let names = [
            "torso",
            "left thigh",
            "left shank",
            "left foot",
            "right thigh",
            "right shank",
            "right foot",
        ];
        // Knee placed forward of the hip-ankle line (two-link inverse kinematics).
        let knee = |hip: (f64, f64), ankle: (f64, f64)| {
            let (dx, dz) = (ankle.0 - hip.0, ankle.1 - hip.1);
            let d = (dx * dx + dz * dz).sqrt().min(thigh + shank - 1e-9);
            let a = (thigh * thigh - shank * shank + d * d) / (2.0 * d);
            let hgt = (thigh * thigh - a * a).max(0.0).sqrt();
            let (ux, uz) = (dx / d, dz / d);
            (hip.0 + a * ux - hgt * uz, hip.1 + a * uz + hgt * ux)
        };
        let n = 60;
        let (t_push, t_lift, t_land, t_settle, t_end) = (0.08, 0.18, 0.44, 0.46, 0.58);
        let (vx, g) = (0.8, 9.81);
        let smooth = |s: f64| s * s * (3.0 - 2.0 * s);
        let hip_at = |t: f64| -> (f64, f64) {
            if t < t_push {
                (0.02 + 0.04 * (t / t_lift).powi(2), 0.36 - 0.08 * (t / t_push).powi(2))
            } else if t < t_lift {
                let s = (t - t_push) / (t_lift - t_push);
                (0.02 + 0.04 * (t / t_lift).powi(2), 0.28 + 0.115 * smooth(s))
            } else if t < t_land {
                let tau = t - t_lift;
                let vz = g * (t_land - t_lift) / 2.0;
                (0.06 + vx * tau, 0.395 + vz * tau - 0.5 * g * tau * tau)
            } else {
                let x_land = 0.06 + vx * (t_land - t_lift);
                let tau = t - t_land;
                let z = if t < t_settle {
                    0.395 - 0.6 * tau
                } else {
                    0.383 - 0.06 * ((t - t_settle) / (t_end - t_settle) * std::f64::consts::PI).sin()
                };
                (x_land + 0.04 * (1.0 - (-tau / 0.03).exp()), z)
            }
        };
        // Ankles: planted until liftoff, swung forward in flight, the right one lands first.
        let lift_hip = hip_at(t_lift);
        let land_hip = hip_at(t_land);
        let ankle_at = |t: f64, sgn: f64| -> (f64, f64) {
            let x_stance = 0.02 + 0.015 * sgn;
            let rel_lift = (x_stance - lift_hip.0, -lift_hip.1);
            let right = sgn > 0.0;
            let rel_land = (0.035 + 0.015 * sgn, -land_hip.1 + if right { 0.0 } else { 0.02 });
            let hip = hip_at(t);
            if t < t_lift {
                (x_stance, 0.0)
            } else if t < t_land {
                let u = (t - t_lift) / (t_land - t_lift);
                let s = smooth(u);
                let tuck = 0.09 * (std::f64::consts::PI * u).sin();
                let rel = (
                    rel_lift.0 + s * (rel_land.0 - rel_lift.0),
                    rel_lift.1 + s * (rel_land.1 - rel_lift.1) + tuck,
                );
                (hip.0 + rel.0, hip.1 + rel.1)
            } else if right {
                (land_hip.0 + rel_land.0, 0.0)
            } else if t < t_settle {
                (hip.0 + rel_land.0, 0.02 * (t_settle - t) / (t_settle - t_land))
            } else {
                (hip_at(t_settle).0 + rel_land.0, 0.0)
            }
        };
        let mut frames = Vec::new();
        let mut apex = (0.0, 0.0);
        for i in 0..n {
            let t = t_end * i as f64 / (n - 1) as f64;
            let hip = hip_at(t);
            let phase = if t < t_lift {
                "double_support"
            } else if t < t_land {
                "flight"
            } else if t < t_settle {
                "right_support"
            } else {
                "double_support"
            };
            if hip.1 > apex.1 {
                apex = (t, hip.1);
            }
            let mut segments = vec![[hip, (hip.0 + 0.04, hip.1 + torso)]];
            for sgn in [-1.0, 1.0] {
                let ankle = ankle_at(t, sgn);
                let k = knee(hip, ankle);
                segments.push([hip, k]);
                segments.push([k, ankle]);
                segments.push([ankle, (ankle.0 + foot, ankle.1)]);
            }
            frames.push(AnimationFrame {
                time: t,
                segments,
                torso_height: hip.1 + torso / 2.0,
                phase: phase.to_string(),
            });
        }
        Animation {
            title: title.to_string(),
            link_names: names.iter().map(|s| s.to_string()).collect(),
            frames,
            events: vec![
                (t_push, "push-off".to_string()),
                (t_lift, "liftoff".to_string()),
                (apex.0, "apex".to_string()),
                (t_land, "touchdown".to_string()),
            ],
            standing_height: 0.36 + torso / 2.0,
        }
    }

    /// The text of the `<script type="application/json" id="data">` element.
    pub(super) fn data_text(html: &str) -> &str {
        let open = "<script type=\"application/json\" id=\"data\">";
        let start = html.find(open).expect("data element") + open.len();
        let len = html[start..].find("</script>").expect("end of data element");
        &html[start..start + len]
    }

    #[test]
    fn page_is_self_contained_and_has_the_controls() {
        let html = animation_html(&jump_animation("Jump"));
        for id in [
            "id=\"robot\"",
            "id=\"trace\"",
            "type=\"range\" id=\"scrubber\"",
            "id=\"play\"",
            "id=\"speed\"",
            "id=\"readout\"",
        ] {
            assert!(html.contains(id), "missing {id}");
        }
        for v in ["\"0.1\"", "\"0.25\"", "\"1\" selected"] {
            assert!(html.contains(&format!("<option value={v}")), "speed option {v}");
        }
        for bad in ["http://", "https://", "src=", "@import", "url("] {
            assert!(!html.contains(bad), "page refers to something outside: {bad}");
        }
        assert!(html.contains("<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none';"));
        assert_eq!(html.matches("<script").count(), 3);
        assert_eq!(html.matches("</script>").count(), 3);
    }

    #[test]
    fn data_round_trips_and_is_rounded() {
        let a = jump_animation("Jump");
        let html = animation_html(&a);
        let v: Value = serde_json::from_str(data_text(&html)).unwrap();
        assert_eq!(v["t"].as_array().unwrap().len(), a.frames.len());
        assert_eq!(v["seg"][5].as_array().unwrap().len(), 4 * a.link_names.len());
        assert_eq!(v["links"][1], "left thigh");
        assert_eq!(v["phase"][0], "double_support");
        assert_eq!(v["events"][1][1], "liftoff");
        assert_eq!(v["standing"], json!(0.51));
        let x = v["seg"][7][2].as_f64().unwrap();
        assert_eq!((x * 1e5).round() / 1e5, x);
        assert!((x - a.frames[7].segments[0][1].0).abs() <= 5e-6);
    }

    #[test]
    fn script_breaking_text_is_escaped() {
        let mut a = jump_animation("Jump </script><script>alert(1)</script> & <!-- \u{2028} \"q\" 'a'");
        a.link_names[0] = "</SCRIPT> torso".to_string();
        a.events.push((0.1, "<b>".to_string()));
        a.frames[3].phase = "</script>".to_string();
        let html = animation_html(&a);
        assert_eq!(html.to_ascii_lowercase().matches("</script>").count(), 3);
        assert!(!html.contains("<!--"));
        assert!(html.contains("<title>Jump &lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt; &amp; &lt;!-- "));
        let v: Value = serde_json::from_str(data_text(&html)).unwrap();
        assert_eq!(v["title"].as_str().unwrap(), a.title);
        assert_eq!(v["links"][0], "</SCRIPT> torso");
        assert_eq!(v["phase"][3], "</script>");
    }

    #[test]
    fn non_finite_values_become_null() {
        let mut a = jump_animation("Jump");
        a.frames[2].segments[1][0].0 = f64::NAN;
        a.frames[2].torso_height = f64::INFINITY;
        a.standing_height = f64::NAN;
        let html = animation_html(&a);
        let v: Value = serde_json::from_str(data_text(&html)).unwrap();
        assert!(v["seg"][2][4].is_null());
        assert!(v["h"][2].is_null());
        assert!(v["standing"].is_null());
    }

    #[test]
    fn empty_animation_still_makes_a_page() {
        let a = Animation {
            title: String::new(),
            link_names: Vec::new(),
            frames: Vec::new(),
            events: Vec::new(),
            standing_height: 0.5,
        };
        let html = animation_html(&a);
        let v: Value = serde_json::from_str(data_text(&html)).unwrap();
        assert_eq!(v["t"], json!([]));
    }
}

/// The page in headless Chromium, through [`crate::browser_test`]: drawing, scrubbing, keys,
/// playback, an empty page and the error hooks. Skipped with a note when Chromium is missing,
/// except under `CI`, where that is an error. `PAMKIT_BROWSER_OUT=<folder>` keeps the pages and a
/// screenshot there.
#[cfg(test)]
mod browser_tests {
    use super::tests::jump_animation;
    use super::*;
    use crate::browser_test::{body_attributes, chromium, chromium_available, load, url};
    use std::path::PathBuf;
    use std::time::Instant;

    /// A fresh folder for one test run, removed on drop unless kept.
    struct Scratch {
        dir: PathBuf,
        keep: bool,
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            if !self.keep && !std::thread::panicking() {
                let _ = std::fs::remove_dir_all(&self.dir);
            }
        }
    }

    #[test]
    fn page_draws_scrubs_and_plays_in_chromium() {
        if !chromium_available() {
            return;
        }
        let started = Instant::now();
        let kept = std::env::var_os("PAMKIT_BROWSER_OUT").map(PathBuf::from);
        let scratch = Scratch {
            dir: kept.clone().unwrap_or_else(|| {
                let nanos = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .unwrap()
                    .as_nanos();
                std::env::temp_dir().join(format!("pamkit-animation-{}-{nanos}", std::process::id()))
            }),
            keep: kept.is_some(),
        };
        let dir = &scratch.dir;
        std::fs::create_dir_all(dir).unwrap();

        let anim = jump_animation("Jump </script><b>test</b> & \"quotes\"");
        let n = anim.frames.len();
        let links = anim.link_names.len();
        let page = dir.join("jump.html");
        std::fs::write(&page, animation_html(&anim)).unwrap();
        let empty = dir.join("empty.html");
        let no_frames = Animation {
            title: "nothing".into(),
            link_names: vec![],
            frames: vec![],
            events: vec![],
            standing_height: f64::NAN,
        };
        std::fs::write(&empty, animation_html(&no_frames)).unwrap();
        // The error hooks must see a thrown error and a blocked outside image.
        let broken = dir.join("broken.html");
        let injected =
            "<img src=\"https://example.invalid/x.png\" alt=\"\"><script>throw new Error('boom')</script></body>";
        std::fs::write(&broken, animation_html(&anim).replace("</body>", injected)).unwrap();

        let last = n - 1;
        let scrub = n / 2;
        let screenshot = dir.join("jump.png");
        let (first, lastf, scrubbed, keyed, played, nothing, plain, errors) = std::thread::scope(|s| {
            let first = s.spawn(|| load(dir, &page, "frame0", "frame=0"));
            let lastf = s.spawn(|| load(dir, &page, "framelast", &format!("frame={last}")));
            let scrubbed = s.spawn(|| load(dir, &page, "scrub", &format!("scrub={scrub}")));
            let keyed = s.spawn(|| {
                load(
                    dir,
                    &page,
                    "keys",
                    "frame=10&keys=ArrowRight,ArrowRight,ArrowRight,ArrowLeft",
                )
            });
            let played = s.spawn(|| load(dir, &page, "play", "keys=Space"));
            let nothing = s.spawn(|| load(dir, &empty, "empty", "frame=0"));
            let plain = s.spawn(|| load(dir, &page, "plain", ""));
            let errors = s.spawn(|| {
                let dom = chromium(dir, "broken", &url(&broken, ""), &["--dump-dom".to_string()]);
                body_attributes(&dom)["data-errors"].clone()
            });
            let shot = s.spawn(|| {
                let args = [
                    format!("--screenshot={}", screenshot.display()),
                    "--window-size=900,700".to_string(),
                ];
                chromium(dir, "screenshot", &url(&page, &format!("frame={}", n * 2 / 5)), &args);
            });
            shot.join().unwrap();
            (
                first.join().unwrap(),
                lastf.join().unwrap(),
                scrubbed.join().unwrap(),
                keyed.join().unwrap(),
                played.join().unwrap(),
                nothing.join().unwrap(),
                plain.join().unwrap(),
                errors.join().unwrap(),
            )
        });

        let links_s = links.to_string();
        for (tag, a, frame) in [
            ("frame=0", &first, 0),
            ("frame=last", &lastf, last),
            ("scrub", &scrubbed, scrub),
        ] {
            assert_eq!(a["data-frame"], frame.to_string(), "{tag}: {a:?}");
            assert_eq!(a["data-segments"], links_s, "{tag}: {a:?}");
            assert_eq!(a["data-frame-count"], n.to_string(), "{tag}: {a:?}");
            assert!(
                a["data-pixels"].parse::<f64>().unwrap() > 0.0,
                "{tag}: nothing drawn: {a:?}"
            );
        }
        assert_ne!(first["data-checksum"], lastf["data-checksum"]);
        assert_ne!(first["data-checksum"], scrubbed["data-checksum"]);
        assert_ne!(first["data-pixels"], lastf["data-pixels"]);
        assert_eq!(keyed["data-frame"], "12", "{keyed:?}");
        // Space starts playback at 1x. How far it gets in the 2 s of virtual time depends on when
        // Chromium runs animation frames (on a busy machine, possibly none), so: still playing, or
        // stopped at the last frame.
        let played_to: usize = played["data-frame"].parse().unwrap();
        match played["data-playing"].as_str() {
            "1" => {}
            "0" => assert_eq!(played_to, last, "space did not start playback to the end: {played:?}"),
            _ => panic!("no data-playing: {played:?}"),
        }
        assert_eq!(nothing["data-segments"], "0", "{nothing:?}");
        assert_eq!(nothing["data-frame-count"], "0", "{nothing:?}");
        assert_eq!(plain["data-frame"], "0", "{plain:?}");
        assert_eq!(plain["data-segments"], links_s, "{plain:?}");
        assert!(!plain.contains_key("data-hooks"), "{plain:?}");
        assert!(errors.contains("boom"), "thrown error not recorded: {errors:?}");
        assert!(
            errors.contains("blocked by CSP: https://example.invalid/x.png"),
            "{errors:?}"
        );

        let png = std::fs::read(&screenshot).expect("screenshot written");
        assert_eq!(&png[1..4], b"PNG");
        let (w, h) = (
            u32::from_be_bytes(png[16..20].try_into().unwrap()),
            u32::from_be_bytes(png[20..24].try_into().unwrap()),
        );
        assert_eq!((w, h), (900, 700));
        eprintln!(
            "browser test: {} in {:.1} s{}",
            dir.display(),
            started.elapsed().as_secs_f64(),
            if scratch.keep { " (kept)" } else { "" }
        );
    }
}
