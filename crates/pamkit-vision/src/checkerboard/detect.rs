//! Checkerboard corner detection: saddle points of the smoothed image (the Hessian's negative
//! determinant), a ring test that keeps only X-junctions, grid growth by local homographies
//! from a seed corner, orientation by handedness and square colours, and sub-pixel refinement
//! by OpenCV's `cornerSubPix` gradient-orthogonality iteration.
//!
//! Squares should be at least about 12 px wide in the image; the whole board must be visible.

use super::Board;
use crate::filter::Plane;
use crate::homography::{Homography, fit_homography};
use image::GrayImage;
use std::collections::HashMap;

/// Smoothing of the image before the saddle response (px).
const RESPONSE_SIGMA_PX: f64 = 1.5;
/// Radius of the ring the X-junction test samples (px).
const RING_RADIUS_PX: f64 = 5.0;
/// Samples on that ring.
const RING_SAMPLES: usize = 48;
/// Smallest grey-level contrast on the ring.
const MIN_CONTRAST: f64 = 20.0;
/// Seeds tried before giving up.
const MAX_SEEDS: usize = 25;

/// The board's inner corners found in an image.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// Sub-pixel corner positions (px) in board order (row by row, see [`Board`]).
    pub corners_px: Vec<[f64; 2]>,
}

/// Why no board was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DetectError {
    /// Too few X-junction corners in the image.
    #[error("board not found: {found} checkerboard corner candidates, the {cols}x{rows} board needs {needed}")]
    TooFewCorners {
        /// Candidates found.
        found: usize,
        /// Needed (cols × rows).
        needed: usize,
        /// Board columns.
        cols: usize,
        /// Board rows.
        rows: usize,
    },
    /// Corners were found but no complete grid of the board's size.
    #[error(
        "board not found: the largest grid of corners is {got_cols}x{got_rows} ({count} corners), expected {cols}x{rows} (is the whole board in view and the size right?)"
    )]
    NoGrid {
        /// Width of the largest grid grown.
        got_cols: usize,
        /// Height of the largest grid grown.
        got_rows: usize,
        /// Corners in it.
        count: usize,
        /// Board columns.
        cols: usize,
        /// Board rows.
        rows: usize,
    },
}

/// Find the inner corners of `board` in `image`, ordered as the board numbers them.
pub fn detect(image: &GrayImage, board: &Board) -> Result<Detection, DetectError> {
    let raw = Plane::from_gray(image);
    let smooth = raw.blurred(RESPONSE_SIGMA_PX);
    let candidates = candidates(&smooth);
    let needed = board.n_corners();
    if candidates.len() < needed {
        return Err(DetectError::TooFewCorners {
            found: candidates.len(),
            needed,
            cols: board.cols,
            rows: board.rows,
        });
    }
    let grid = find_grid(&candidates, board)?;
    let ordered = orient(&grid, &smooth, board);
    let spacing = min_spacing(&ordered, board.cols);
    let half = (0.4 * spacing).floor().clamp(2.0, 7.0) as isize;
    let corners_px = ordered.iter().map(|&p| corner_subpix(&raw, p, half)).collect();
    Ok(Detection { corners_px })
}

/// X-junction candidates: local maxima of the saddle response `Ixy² − Ixx·Iyy` (the negative
/// Hessian determinant, large only where two edges cross), each passing the ring test, at
/// sub-pixel positions from a quadratic fit. Saddle-point detector (Lucchese & Mitra 2002).
fn candidates(s: &Plane) -> Vec<[f64; 2]> {
    let (w, h) = (s.width as isize, s.height as isize);
    let mut resp = vec![0.0f32; s.data.len()];
    let mut max_r = 0.0f32;
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let c = s.at(x, y);
            let ixx = s.at(x + 1, y) - 2.0 * c + s.at(x - 1, y);
            let iyy = s.at(x, y + 1) - 2.0 * c + s.at(x, y - 1);
            let ixy = 0.25 * (s.at(x + 1, y + 1) - s.at(x + 1, y - 1) - s.at(x - 1, y + 1) + s.at(x - 1, y - 1));
            let r = (ixy * ixy - ixx * iyy).max(0.0);
            resp[(y * w + x) as usize] = r;
            max_r = max_r.max(r);
        }
    }
    if max_r <= 0.0 {
        return Vec::new();
    }
    let thresh = 0.02 * max_r;
    let at = |x: isize, y: isize| resp[(y.clamp(0, h - 1) * w + x.clamp(0, w - 1)) as usize];
    let margin = RING_RADIUS_PX.ceil() as isize + 2;
    let mut out = Vec::new();
    for y in margin..h - margin {
        for x in margin..w - margin {
            let r = at(x, y);
            if r < thresh {
                continue;
            }
            let mut is_max = true;
            'nms: for dy in -3..=3isize {
                for dx in -3..=3isize {
                    let o = at(x + dx, y + dy);
                    // Ties go to the first pixel in raster order.
                    if o > r || (o == r && (dy < 0 || (dy == 0 && dx < 0))) {
                        is_max = false;
                        break 'nms;
                    }
                }
            }
            if !is_max {
                continue;
            }
            let sub = |a: f32, b: f32, c: f32| {
                let d = a - 2.0 * b + c;
                if d < 0.0 {
                    f64::from((0.5 * (a - c) / d).clamp(-0.5, 0.5))
                } else {
                    0.0
                }
            };
            let px = x as f64 + sub(at(x - 1, y), r, at(x + 1, y));
            let py = y as f64 + sub(at(x, y - 1), r, at(x, y + 1));
            if ring_is_x_junction(s, px, py) {
                out.push([px, py]);
            }
        }
    }
    out
}

/// Whether the ring around (x, y) reads dark–bright–dark–bright: exactly four sign changes
/// about the ring's mid grey, each run at least three samples long, and enough contrast.
fn ring_is_x_junction(s: &Plane, x: f64, y: f64) -> bool {
    let vals: Vec<f64> = (0..RING_SAMPLES)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / RING_SAMPLES as f64;
            s.sample(x + RING_RADIUS_PX * a.cos(), y + RING_RADIUS_PX * a.sin())
        })
        .collect();
    let (lo, hi) = vals
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
    if hi - lo < MIN_CONTRAST {
        return false;
    }
    let mid = 0.5 * (lo + hi);
    let signs: Vec<bool> = vals.iter().map(|&v| v > mid).collect();
    let Some(start) = (0..RING_SAMPLES).find(|&k| signs[k] != signs[(k + RING_SAMPLES - 1) % RING_SAMPLES]) else {
        return false;
    };
    let mut runs = Vec::new();
    let mut len = 0;
    for k in 0..RING_SAMPLES {
        let i = (start + k) % RING_SAMPLES;
        if k > 0 && signs[i] != signs[(i + RING_SAMPLES - 1) % RING_SAMPLES] {
            runs.push(len);
            len = 0;
        }
        len += 1;
    }
    runs.push(len);
    runs.len() == 4 && runs.iter().all(|&r| r >= 3)
}

/// A grid of candidates: grid cell (i, j) → pixel.
type Grid = HashMap<(i32, i32), [f64; 2]>;

/// Grow grids from seeds near the candidates' centre until one has exactly the board's size.
fn find_grid(cands: &[[f64; 2]], board: &Board) -> Result<Grid, DetectError> {
    let n = cands.len();
    let (mx, my) = cands
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p[0] / n as f64, b + p[1] / n as f64));
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| dist2(cands[a], [mx, my]).total_cmp(&dist2(cands[b], [mx, my])));
    let mut best = (0, 0, 0);
    for &seed in order.iter().take(MAX_SEEDS) {
        let Some(grid) = grow(cands, seed) else {
            continue;
        };
        let (w, h) = extent(&grid);
        let fits = (w == board.cols && h == board.rows) || (w == board.rows && h == board.cols);
        if fits && grid.len() == board.n_corners() {
            return Ok(grid);
        }
        if grid.len() > best.2 {
            best = (w, h, grid.len());
        }
    }
    Err(DetectError::NoGrid {
        got_cols: best.0,
        got_rows: best.1,
        count: best.2,
        cols: board.cols,
        rows: board.rows,
    })
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// Width and height (in cells) of a grid.
fn extent(g: &Grid) -> (usize, usize) {
    let (mut i0, mut i1, mut j0, mut j1) = (i32::MAX, i32::MIN, i32::MAX, i32::MIN);
    for &(i, j) in g.keys() {
        (i0, i1, j0, j1) = (i0.min(i), i1.max(i), j0.min(j), j1.max(j));
    }
    if g.is_empty() {
        (0, 0)
    } else {
        ((i1 - i0 + 1) as usize, (j1 - j0 + 1) as usize)
    }
}

/// Grow a grid from `seed`: its nearest neighbour and the nearest one roughly square to it
/// span cells (1, 0) and (0, 1); then every cell next to the grid is predicted by a homography
/// (or affine map) fitted to the grid cells within two cells of it and takes the nearest free
/// candidate within 30 % of a cell. Grid growth as in Geiger et al. 2012 (libcbdetect).
fn grow(cands: &[[f64; 2]], seed: usize) -> Option<Grid> {
    let s = cands[seed];
    let mut near: Vec<usize> = (0..cands.len()).filter(|&k| k != seed).collect();
    near.sort_by(|&a, &b| dist2(cands[a], s).total_cmp(&dist2(cands[b], s)));
    let &a = near.first()?;
    let va = [cands[a][0] - s[0], cands[a][1] - s[1]];
    let la = dist2(cands[a], s).sqrt();
    let b = near.iter().take(8).copied().find(|&k| {
        let vb = [cands[k][0] - s[0], cands[k][1] - s[1]];
        let lb = (vb[0] * vb[0] + vb[1] * vb[1]).sqrt();
        let cos = (va[0] * vb[0] + va[1] * vb[1]) / (la * lb);
        k != a && cos.abs() < 0.6 && lb < 2.0 * la
    })?;
    let mut grid: Grid = HashMap::new();
    let mut used = vec![false; cands.len()];
    for (cell, k) in [((0, 0), seed), ((1, 0), a), ((0, 1), b)] {
        grid.insert(cell, cands[k]);
        used[k] = true;
    }
    loop {
        let mut frontier: Vec<(i32, i32)> = grid
            .keys()
            .flat_map(|&(i, j)| [(i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)])
            .filter(|c| !grid.contains_key(c))
            .collect();
        frontier.sort_unstable();
        frontier.dedup();
        let mut added = false;
        for cell in frontier {
            if grid.len() > 2 * cands.len() {
                return None;
            }
            let Some((pred, step)) = predict(&grid, cell) else {
                continue;
            };
            let best = (0..cands.len())
                .filter(|&k| !used[k])
                .min_by(|&x, &y| dist2(cands[x], pred).total_cmp(&dist2(cands[y], pred)));
            if let Some(k) = best
                && dist2(cands[k], pred).sqrt() < 0.3 * step
            {
                grid.insert(cell, cands[k]);
                used[k] = true;
                added = true;
            }
        }
        if !added {
            return Some(grid);
        }
    }
}

/// The predicted pixel of grid cell `cell` and the local cell size (px), from the grid cells
/// within two cells of it: a homography from six or more well-spread ones, else an affine map
/// (least squares, three or more).
fn predict(grid: &Grid, cell: (i32, i32)) -> Option<([f64; 2], f64)> {
    let local: Vec<([f64; 2], [f64; 2])> = grid
        .iter()
        .filter(|((i, j), _)| (i - cell.0).abs() <= 2 && (j - cell.1).abs() <= 2)
        .map(|(&(i, j), &p)| ([f64::from(i), f64::from(j)], p))
        .collect();
    let distinct = |k: usize| {
        let mut v: Vec<i64> = local.iter().map(|(g, _)| g[k] as i64).collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    };
    if local.len() < 3 || distinct(0) < 2 || distinct(1) < 2 {
        return None;
    }
    let (src, dst): (Vec<[f64; 2]>, Vec<[f64; 2]>) = local.iter().copied().unzip();
    let h: Homography = match fit_homography(&src, &dst) {
        Ok(h) if local.len() >= 6 => h,
        _ => Homography::fit_affine(&src, &dst)?,
    };
    let c = [f64::from(cell.0), f64::from(cell.1)];
    let p = h.apply(c)?;
    let px = h.apply([c[0] + 1.0, c[1]])?;
    let py = h.apply([c[0], c[1] + 1.0])?;
    let step = dist2(p, px).sqrt().min(dist2(p, py).sqrt());
    (step.is_finite() && step > 1.0).then_some((p, step))
}

/// The grid's corners in board order: axes turned so that +i then +j run clockwise in the
/// image (the camera sees the printed side), i along the board's `cols`, and of the remaining
/// half-turn ambiguity the one whose squares' colours match the board's (for a board with
/// `cols + rows` even, whose colours cannot tell, the one with corner 0 nearer the image's
/// top-left).
fn orient(grid: &Grid, smooth: &Plane, board: &Board) -> Vec<[f64; 2]> {
    let (i0, j0) = grid
        .keys()
        .fold((i32::MAX, i32::MAX), |(a, b), &(i, j)| (a.min(i), b.min(j)));
    let (w, h) = extent(grid);
    let (w, h) = (w as i32, h as i32);
    let get = |i: i32, j: i32| grid.get(&(i + i0, j + j0)).copied().unwrap_or([0.0, 0.0]);
    // Mean image directions of +i and +j.
    let (mut di, mut dj) = ([0.0, 0.0], [0.0, 0.0]);
    for j in 0..h {
        for i in 0..w {
            let p = get(i, j);
            if i + 1 < w {
                let q = get(i + 1, j);
                di = [di[0] + q[0] - p[0], di[1] + q[1] - p[1]];
            }
            if j + 1 < h {
                let q = get(i, j + 1);
                dj = [dj[0] + q[0] - p[0], dj[1] + q[1] - p[1]];
            }
        }
    }
    let flip_j = di[0] * dj[1] - di[1] * dj[0] < 0.0;
    // Cell (i, j) of the handed grid, whose width is w and height h.
    let handed = |i: i32, j: i32| if flip_j { get(i, h - 1 - j) } else { get(i, j) };
    let (cols, rows) = (board.cols as i32, board.rows as i32);
    // Candidate maps from board corner (i, j) to a pixel, keeping the handedness.
    let mut maps: Vec<CornerMap<'_>> = Vec::new();
    if w == cols && h == rows {
        maps.push(Box::new(handed));
        maps.push(Box::new(move |i, j| handed(w - 1 - i, h - 1 - j)));
    }
    if w == rows && h == cols {
        // A quarter turn: board +i along the grid's +j, board +j along the grid's −i.
        maps.push(Box::new(move |i, j| handed(w - 1 - j, i)));
        maps.push(Box::new(move |i, j| handed(j, h - 1 - i)));
    }
    let score = |m: &dyn Fn(i32, i32) -> [f64; 2]| {
        let mut s = 0.0;
        for j in 0..rows - 1 {
            for i in 0..cols - 1 {
                let c = [m(i, j), m(i + 1, j), m(i, j + 1), m(i + 1, j + 1)];
                let x = c.iter().map(|p| p[0]).sum::<f64>() / 4.0;
                let y = c.iter().map(|p| p[1]).sum::<f64>() / 4.0;
                // The square between corners (i, j) and (i+1, j+1) is black when i + j is even.
                let sign = if (i + j) % 2 == 0 { -1.0 } else { 1.0 };
                s += sign * smooth.sample(x, y);
            }
        }
        s
    };
    let mut best: Option<(f64, f64, usize)> = None;
    for (k, m) in maps.iter().enumerate() {
        let sc = score(m.as_ref());
        let o = m(0, 0);
        let tl = o[0] + o[1];
        let better = match best {
            None => true,
            Some((bs, btl, _)) => {
                sc > bs + 1e-6 * bs.abs().max(1.0) || ((sc - bs).abs() <= 1e-6 * bs.abs().max(1.0) && tl < btl)
            }
        };
        if better {
            best = Some((sc, tl, k));
        }
    }
    let Some((_, _, k)) = best else {
        return Vec::new();
    };
    let m = &maps[k];
    (0..rows)
        .flat_map(|j| (0..cols).map(move |i| (i, j)))
        .map(|(i, j)| m(i, j))
        .collect()
}

/// A map from board corner (i, j) to its pixel.
type CornerMap<'a> = Box<dyn Fn(i32, i32) -> [f64; 2] + 'a>;

/// The smallest distance between grid neighbours (px).
fn min_spacing(c: &[[f64; 2]], cols: usize) -> f64 {
    let mut s = f64::MAX;
    for (k, p) in c.iter().enumerate() {
        if (k + 1) % cols != 0
            && let Some(q) = c.get(k + 1)
        {
            s = s.min(dist2(*p, *q).sqrt());
        }
        if let Some(q) = c.get(k + cols) {
            s = s.min(dist2(*p, *q).sqrt());
        }
    }
    s
}

/// Sub-pixel corner: the point q for which the image gradient at every point p of a
/// `(2·half+1)²` window is orthogonal to p − q, solved by least squares and iterated with a
/// Gaussian window weight; the start is kept if the iteration leaves the window. OpenCV
/// `cornerSubPix` (Förstner & Gülch 1987).
pub fn corner_subpix(img: &Plane, start: [f64; 2], half: isize) -> [f64; 2] {
    let mut q = start;
    for _ in 0..40 {
        let (mut a, mut b, mut c, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for dy in -half..=half {
            for dx in -half..=half {
                let (px, py) = (q[0] + dx as f64, q[1] + dy as f64);
                let gx = 0.5 * (img.sample(px + 1.0, py) - img.sample(px - 1.0, py));
                let gy = 0.5 * (img.sample(px, py + 1.0) - img.sample(px, py - 1.0));
                let (ux, uy) = (dx as f64 / half as f64, dy as f64 / half as f64);
                let wgt = (-(ux * ux + uy * uy)).exp();
                let (gxx, gxy, gyy) = (gx * gx * wgt, gx * gy * wgt, gy * gy * wgt);
                a += gxx;
                b += gxy;
                c += gyy;
                b1 += gxx * px + gxy * py;
                b2 += gxy * px + gyy * py;
            }
        }
        let det = a * c - b * b;
        let well_posed = det.abs() > 1e-12 * (a * c).abs().max(1e-300);
        if !well_posed {
            break;
        }
        let nq = [(c * b1 - b * b2) / det, (a * b2 - b * b1) / det];
        if !(nq[0].is_finite() && nq[1].is_finite()) || dist2(nq, start).sqrt() > half as f64 {
            return start;
        }
        let moved = dist2(nq, q).sqrt();
        q = nq;
        if moved < 1e-3 {
            break;
        }
    }
    q
}

#[cfg(test)]
mod tests;
