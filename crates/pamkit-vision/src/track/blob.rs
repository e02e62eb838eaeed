//! Marker blobs: the pixels inside a marker's HSV window, grouped into 8-connected components
//! (connected-component labelling by flood fill), each with a sub-pixel centroid.

use super::hsv::{Hsv, HsvWindow, chroma, rgb_to_hsv};
use super::markers_file::MarkerSpec;
use image::RgbImage;

/// Pixels beyond a component's bounding box that may still carry part of the marker
/// (anti-aliased and blurred edges).
pub const EDGE_RING_PX: usize = 3;

/// Share of the blob's mean chroma below which a pixel counts for nothing (noise floor).
pub const CHROMA_FLOOR: f64 = 0.25;

/// One blob of a marker's colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blob {
    /// Sub-pixel centroid (px; origin at the centre of the top-left pixel).
    pub centroid_px: [f64; 2],
    /// Pixels inside the colour window.
    pub area_px: usize,
}

/// An RGB frame converted once to HSV (and chroma), shared by every marker's search.
#[derive(Debug, Clone)]
pub struct HsvFrame {
    /// Width (px).
    pub width: usize,
    /// Height (px).
    pub height: usize,
    /// Row-major HSV in OpenCV units.
    pub hsv: Vec<Hsv>,
    /// Row-major chroma, max − min of RGB (0–255).
    pub chroma: Vec<f32>,
}

impl HsvFrame {
    /// Convert an RGB frame.
    pub fn new(img: &RgbImage) -> HsvFrame {
        let n = img.pixels().len();
        let mut hsv = Vec::with_capacity(n);
        let mut ch = Vec::with_capacity(n);
        for p in img.pixels() {
            hsv.push(rgb_to_hsv(p.0));
            ch.push(chroma(p.0) as f32);
        }
        HsvFrame {
            width: img.width() as usize,
            height: img.height() as usize,
            hsv,
            chroma: ch,
        }
    }
}

/// Every blob of `marker`'s colour in the frame whose area is within the marker's limits.
///
/// Centroid: an area centroid with an anti-aliasing weight, each pixel of the component and of
/// a ring of [`EDGE_RING_PX`] around it (whose hue is in the window) weighted by its chroma
/// less a floor of [`CHROMA_FLOOR`] × the component's mean chroma; chroma is linear in the
/// share of the pixel the marker covers against a grey background (hexcone model, Smith 1978),
/// so edge pixels count by coverage, and the floor keeps background noise out.
pub fn find_blobs(frame: &HsvFrame, marker: &MarkerSpec) -> Vec<Blob> {
    let (w, h) = (frame.width, frame.height);
    let win = &marker.window;
    let mask: Vec<bool> = frame.hsv.iter().map(|c| win.contains(*c)).collect();
    // 0 = not yet labelled; components are numbered from 1.
    let mut label = vec![0u32; w * h];
    let mut blobs = Vec::new();
    let mut stack = Vec::new();
    let mut next = 0u32;
    for start in 0..w * h {
        if !mask[start] || label[start] != 0 {
            continue;
        }
        next += 1;
        label[start] = next;
        stack.push(start);
        let mut pixels = Vec::new();
        while let Some(i) = stack.pop() {
            pixels.push(i);
            let (x, y) = ((i % w) as isize, (i / w) as isize);
            for dy in -1..=1isize {
                for dx in -1..=1isize {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= w as isize || ny >= h as isize {
                        continue;
                    }
                    let j = ny as usize * w + nx as usize;
                    if mask[j] && label[j] == 0 {
                        label[j] = next;
                        stack.push(j);
                    }
                }
            }
        }
        if pixels.len() < marker.min_area_px || pixels.len() > marker.max_area_px {
            continue;
        }
        if let Some(c) = centroid(frame, win, &label, next, &pixels) {
            blobs.push(Blob {
                centroid_px: c,
                area_px: pixels.len(),
            });
        }
    }
    blobs
}

/// The weighted centroid of component `id` (see [`find_blobs`]).
fn centroid(frame: &HsvFrame, win: &HsvWindow, label: &[u32], id: u32, pixels: &[usize]) -> Option<[f64; 2]> {
    let w = frame.width;
    let mean: f64 = pixels.iter().map(|&i| f64::from(frame.chroma[i])).sum::<f64>() / pixels.len() as f64;
    let floor = CHROMA_FLOOR * mean;
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for &i in pixels {
        let (x, y) = (i % w, i / w);
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let x0 = x0.saturating_sub(EDGE_RING_PX);
    let y0 = y0.saturating_sub(EDGE_RING_PX);
    let x1 = (x1 + EDGE_RING_PX).min(w - 1);
    let y1 = (y1 + EDGE_RING_PX).min(frame.height - 1);
    let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let i = y * w + x;
            let own = label[i] == id;
            // Pixels of another component stay out; edge pixels must at least have the hue.
            if !own && (label[i] != 0 || !win.hue_in(frame.hsv[i].h)) {
                continue;
            }
            let wt = f64::from(frame.chroma[i]) - floor;
            if wt > 0.0 {
                sw += wt;
                sx += wt * x as f64;
                sy += wt * y as f64;
            }
        }
    }
    (sw > 0.0).then(|| [sx / sw, sy / sw])
}
