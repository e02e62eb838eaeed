//! HSV colour in OpenCV's 8-bit units (H 0–180, S and V 0–255) and per-marker colour windows,
//! so thresholds published for OpenCV's `cv::inRange` on `COLOR_RGB2HSV` images carry over.

/// A colour in OpenCV's 8-bit HSV units: hue 0–180 (degrees / 2), saturation and value 0–255.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hsv {
    /// Hue, 0 to 180 (180 is the same hue as 0).
    pub h: f64,
    /// Saturation, 0 to 255.
    pub s: f64,
    /// Value, 0 to 255.
    pub v: f64,
}

/// The HSV of an RGB pixel, as OpenCV's `cvtColor(…, COLOR_RGB2HSV)` for 8-bit images
/// (OpenCV imgproc "Color conversions": V = max, S = 255·(V − min)/V, H in degrees / 2).
pub fn rgb_to_hsv(rgb: [u8; 3]) -> Hsv {
    let [r, g, b] = rgb.map(f64::from);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let c = max - min;
    let s = if max > 0.0 { 255.0 * c / max } else { 0.0 };
    let deg = if c <= 0.0 {
        0.0
    } else if max == r {
        60.0 * (g - b) / c
    } else if max == g {
        120.0 + 60.0 * (b - r) / c
    } else {
        240.0 + 60.0 * (r - g) / c
    };
    let deg = if deg < 0.0 { deg + 360.0 } else { deg };
    Hsv {
        h: deg / 2.0,
        s,
        v: max,
    }
}

/// The chroma of an RGB pixel, max − min (0–255; = S·V/255 in OpenCV units). Mixing a colour
/// with any grey scales its chroma by the colour's share and keeps its hue (Smith 1978, the
/// hexcone model), which is why the tracker weights edge pixels by it.
pub fn chroma(rgb: [u8; 3]) -> f64 {
    let [r, g, b] = rgb.map(f64::from);
    r.max(g).max(b) - r.min(g).min(b)
}

/// A marker's colour window, bounds inclusive, in OpenCV units. `h[0] > h[1]` wraps through
/// 180 (red: `[170, 10]` takes 170–180 and 0–10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HsvWindow {
    /// Hue from, to (0–180).
    pub h: [f64; 2],
    /// Saturation from, to (0–255).
    pub s: [f64; 2],
    /// Value from, to (0–255).
    pub v: [f64; 2],
}

impl HsvWindow {
    /// Whether the hue lies in the window (wrapping through 180 when `h[0] > h[1]`).
    pub fn hue_in(&self, h: f64) -> bool {
        let [lo, hi] = self.h;
        if lo <= hi {
            h >= lo && h <= hi
        } else {
            h >= lo || h <= hi
        }
    }

    /// Whether a colour lies in the window (OpenCV's `inRange`, with the hue wrap).
    pub fn contains(&self, c: Hsv) -> bool {
        self.hue_in(c.h) && c.s >= self.s[0] && c.s <= self.s[1] && c.v >= self.v[0] && c.v <= self.v[1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primaries_match_opencv() {
        assert_eq!(rgb_to_hsv([255, 0, 0]).h, 0.0);
        assert_eq!(rgb_to_hsv([0, 255, 0]).h, 60.0);
        assert_eq!(rgb_to_hsv([0, 0, 255]).h, 120.0);
        let c = rgb_to_hsv([128, 64, 64]);
        assert_eq!((c.h, c.v), (0.0, 128.0));
        assert!((c.s - 127.5).abs() < 1e-9);
        assert_eq!(rgb_to_hsv([0, 0, 0]), Hsv { h: 0.0, s: 0.0, v: 0.0 });
    }

    #[test]
    fn red_window_wraps_through_180() {
        let w = HsvWindow {
            h: [170.0, 10.0],
            s: [100.0, 255.0],
            v: [80.0, 255.0],
        };
        assert!(w.contains(rgb_to_hsv([230, 30, 40]))); // hue ≈ 177
        assert!(w.contains(rgb_to_hsv([230, 40, 30]))); // hue ≈ 3
        assert!(!w.contains(rgb_to_hsv([30, 230, 40])));
        assert!(!w.contains(rgb_to_hsv([230, 140, 30]))); // orange, hue ≈ 17
        assert!(!w.contains(rgb_to_hsv([120, 110, 110]))); // grey-ish red: too little saturation
    }

    #[test]
    fn mixing_with_grey_keeps_hue_and_scales_chroma() {
        let m = [220.0, 40.0, 60.0];
        let g = 90.0;
        for a in [0.25, 0.5, 0.75] {
            let px = m.map(|c: f64| (a * c + (1.0 - a) * g).round() as u8);
            assert!((chroma(px) - a * 180.0).abs() <= 1.0);
            assert!((rgb_to_hsv(px).h - rgb_to_hsv([220, 40, 60]).h).abs() < 1.0);
        }
    }
}
