//! Detection on synthetic boards: every corner found, in board order, within a small fraction
//! of a pixel of the truth; boards not found give a clear error.

use super::*;
use crate::checkerboard::synth::{RenderOptions, reference_camera, render, view_poses};

fn board() -> Board {
    Board::new(9, 6, 0.025).unwrap()
}

#[test]
fn finds_every_corner_in_order_with_subpixel_accuracy() {
    let (cam, b) = (reference_camera(), board());
    let poses = view_poses(&cam, &b, 15, 7);
    assert_eq!(poses.len(), 15);
    let mut worst: f64 = 0.0;
    let mut sq = 0.0;
    let mut n = 0.0;
    for (k, p) in poses.iter().enumerate() {
        let v = render(&cam, &b, p, &RenderOptions::default(), k as u64).unwrap();
        let d = detect(&v.image, &b).unwrap_or_else(|e| panic!("view {k}: {e}"));
        assert_eq!(d.corners_px.len(), 54);
        for (a, t) in d.corners_px.iter().zip(&v.corners_px) {
            let e = dist2(*a, *t).sqrt();
            worst = worst.max(e);
            sq += e * e;
            n += 1.0;
        }
    }
    let rms = (sq / n).sqrt();
    eprintln!("corner error: rms {rms:.4} px, worst {worst:.4} px");
    assert!(rms < 0.1, "rms {rms}");
    assert!(worst < 0.4, "worst {worst}");
}

#[test]
fn blank_and_partial_boards_are_not_found() {
    let b = board();
    let blank = GrayImage::from_pixel(320, 240, image::Luma([128]));
    let e = detect(&blank, &b).unwrap_err().to_string();
    assert!(e.contains("board not found"), "{e}");
    // A 9x6 board searched as 10x6.
    let cam = reference_camera();
    let p = view_poses(&cam, &b, 1, 3);
    let v = render(&cam, &b, &p[0], &RenderOptions::default(), 0).unwrap();
    let e = detect(&v.image, &Board::new(10, 6, 0.025).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("board not found") && e.contains("10x6"), "{e}");
}
