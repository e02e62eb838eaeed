//! Grey-level images as `f32` planes: conversion, Gaussian blur and bilinear sampling.

use image::GrayImage;

/// A grey-level image in `f32` (0–255), row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    /// Width (px).
    pub width: usize,
    /// Height (px).
    pub height: usize,
    /// Row-major values.
    pub data: Vec<f32>,
}

impl Plane {
    /// The plane of an 8-bit grey image.
    pub fn from_gray(img: &GrayImage) -> Plane {
        Plane {
            width: img.width() as usize,
            height: img.height() as usize,
            data: img.as_raw().iter().map(|&v| f32::from(v)).collect(),
        }
    }

    /// The value at integer pixel (x, y), clamped to the border.
    pub fn at(&self, x: isize, y: isize) -> f32 {
        let xc = x.clamp(0, self.width as isize - 1) as usize;
        let yc = y.clamp(0, self.height as isize - 1) as usize;
        self.data.get(yc * self.width + xc).copied().unwrap_or(0.0)
    }

    /// The bilinearly interpolated value at (x, y) px, clamped to the border.
    pub fn sample(&self, x: f64, y: f64) -> f64 {
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (xi, yi) = (x0 as isize, y0 as isize);
        let a = f64::from(self.at(xi, yi));
        let b = f64::from(self.at(xi + 1, yi));
        let c = f64::from(self.at(xi, yi + 1));
        let d = f64::from(self.at(xi + 1, yi + 1));
        (a * (1.0 - fx) + b * fx) * (1.0 - fy) + (c * (1.0 - fx) + d * fx) * fy
    }

    /// The plane blurred by a Gaussian of standard deviation `sigma_px` (separable, kernel
    /// radius ⌈3σ⌉, border clamped); `sigma_px <= 0` returns a copy. Gaussian scale space.
    pub fn blurred(&self, sigma_px: f64) -> Plane {
        let blurs = sigma_px > 0.0;
        if !blurs || self.data.is_empty() {
            return self.clone();
        }
        let r = (3.0 * sigma_px).ceil() as isize;
        let k: Vec<f32> = (-r..=r)
            .map(|i| (-(i * i) as f64 / (2.0 * sigma_px * sigma_px)).exp() as f32)
            .collect();
        let sum: f32 = k.iter().sum();
        let k: Vec<f32> = k.iter().map(|v| v / sum).collect();
        let (w, h) = (self.width, self.height);
        let mut tmp = vec![0.0f32; w * h];
        for y in 0..h {
            for x in 0..w {
                let mut acc = 0.0;
                for (o, kv) in (-r..=r).zip(&k) {
                    acc += kv * self.at(x as isize + o, y as isize);
                }
                tmp[y * w + x] = acc;
            }
        }
        let t = Plane {
            width: w,
            height: h,
            data: tmp,
        };
        let mut out = vec![0.0f32; w * h];
        for y in 0..h {
            for x in 0..w {
                let mut acc = 0.0;
                for (o, kv) in (-r..=r).zip(&k) {
                    acc += kv * t.at(x as isize, y as isize + o);
                }
                out[y * w + x] = acc;
            }
        }
        Plane {
            width: w,
            height: h,
            data: out,
        }
    }
}
