//! QA overlay images: a frame with a cross at every tracked centroid and the box of every ROI
//! searched (green when tracked, magenta when the marker was flagged).

use super::tracker::FrameTrack;
use image::{Rgb, RgbImage};

/// Half-length of a centroid cross (px).
pub const CROSS_HALF_PX: i64 = 6;

fn put(img: &mut RgbImage, x: i64, y: i64, c: Rgb<u8>) {
    if x >= 0 && y >= 0 && x < i64::from(img.width()) && y < i64::from(img.height()) {
        img.put_pixel(x as u32, y as u32, c);
    }
}

/// `frame` with the tracking result drawn on it: a yellow cross (with a black outline) at each
/// centroid, each ROI box green (tracked) or magenta (flagged).
pub fn draw_overlay(frame: &RgbImage, track: &FrameTrack) -> RgbImage {
    let mut img = frame.clone();
    let (yellow, black) = (Rgb([255, 230, 0]), Rgb([0, 0, 0]));
    for m in &track.markers {
        if let Some(r) = m.roi {
            let c = if m.flag.is_some() {
                Rgb([255, 0, 255])
            } else {
                Rgb([0, 255, 0])
            };
            let (x0, y0, x1, y1) = (
                r.x0_px.round() as i64,
                r.y0_px.round() as i64,
                r.x1_px.round() as i64,
                r.y1_px.round() as i64,
            );
            for x in x0..=x1 {
                put(&mut img, x, y0, c);
                put(&mut img, x, y1, c);
            }
            for y in y0..=y1 {
                put(&mut img, x0, y, c);
                put(&mut img, x1, y, c);
            }
        }
        if let Some([u, v]) = m.centroid_px {
            let (u, v) = (u.round() as i64, v.round() as i64);
            for (col, width) in [(black, 1), (yellow, 0)] {
                for d in -CROSS_HALF_PX - width..=CROSS_HALF_PX + width {
                    for o in -width..=width {
                        put(&mut img, u + d, v + o, col);
                        put(&mut img, u + o, v + d, col);
                    }
                }
            }
        }
    }
    img
}
