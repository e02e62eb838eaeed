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
