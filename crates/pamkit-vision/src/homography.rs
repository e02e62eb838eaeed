//! Plane-to-image homographies by the normalized direct linear transform.

use nalgebra::{DMatrix, Matrix3, Vector3};

/// A 3 × 3 homography mapping plane points (x, y) to image points (u, v).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Homography(pub Matrix3<f64>);

/// Why no homography was fitted.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum HomographyError {
    /// Fewer than four correspondences, or the two point lists differ in length.
    #[error("a homography needs at least four point pairs, got {0}")]
    TooFewPoints(usize),
    /// The points are (nearly) collinear or coincident.
    #[error("the points are degenerate (collinear or coincident)")]
    Degenerate,
}

impl Homography {
    /// The image of plane point `p`, or `None` if it maps to infinity.
    pub fn apply(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        let v = self.0 * Vector3::new(p[0], p[1], 1.0);
        if v.z.abs() < 1e-300 {
            return None;
        }
        let out = [v.x / v.z, v.y / v.z];
        (out[0].is_finite() && out[1].is_finite()).then_some(out)
    }

    /// The affine map fitted by least squares to three or more point pairs, or `None` if the
    /// plane points are collinear. Linear least squares (normal equations).
    pub fn fit_affine(src: &[[f64; 2]], dst: &[[f64; 2]]) -> Option<Homography> {
        if src.len() < 3 || src.len() != dst.len() {
            return None;
        }
        let mut ata = Matrix3::<f64>::zeros();
        let (mut bu, mut bv) = (Vector3::<f64>::zeros(), Vector3::<f64>::zeros());
        for (s, d) in src.iter().zip(dst) {
            let r = Vector3::new(s[0], s[1], 1.0);
            ata += r * r.transpose();
            bu += r * d[0];
            bv += r * d[1];
        }
        let scale = ata.abs().max();
        let invertible = ata.determinant().abs() > 1e-9 * scale.powi(3);
        if !invertible {
            return None;
        }
        let inv = ata.try_inverse()?;
        let (pu, pv) = (inv * bu, inv * bv);
        Some(Homography(Matrix3::new(
            pu.x, pu.y, pu.z, pv.x, pv.y, pv.z, 0.0, 0.0, 1.0,
        )))
    }
}

/// Similarity transform that moves the points' centroid to the origin and their mean
/// distance from it to √2. Hartley & Zisserman 2003, §4.4.4.
fn normalizer(p: &[[f64; 2]]) -> Option<Matrix3<f64>> {
    let n = p.len() as f64;
    let (mx, my) = p.iter().fold((0.0, 0.0), |(a, b), q| (a + q[0] / n, b + q[1] / n));
    let mean_d = p
        .iter()
        .map(|q| ((q[0] - mx).powi(2) + (q[1] - my).powi(2)).sqrt())
        .sum::<f64>()
        / n;
    if !(mean_d > 1e-12 && mean_d.is_finite()) {
        return None;
    }
    let s = std::f64::consts::SQRT_2 / mean_d;
    Some(Matrix3::new(s, 0.0, -s * mx, 0.0, s, -s * my, 0.0, 0.0, 1.0))
}

/// The homography taking `src` to `dst` (least squares in the algebraic error).
/// Normalized DLT, Hartley & Zisserman 2003, Algorithm 4.2.
pub fn fit_homography(src: &[[f64; 2]], dst: &[[f64; 2]]) -> Result<Homography, HomographyError> {
    if src.len() < 4 || src.len() != dst.len() {
        return Err(HomographyError::TooFewPoints(src.len().min(dst.len())));
    }
    let ts = normalizer(src).ok_or(HomographyError::Degenerate)?;
    let td = normalizer(dst).ok_or(HomographyError::Degenerate)?;
    let n = src.len();
    let mut a = DMatrix::<f64>::zeros(2 * n.max(5), 9);
    for (k, (s, d)) in src.iter().zip(dst).enumerate() {
        let p = ts * Vector3::new(s[0], s[1], 1.0);
        let q = td * Vector3::new(d[0], d[1], 1.0);
        let (x, y, u, v) = (p.x, p.y, q.x, q.y);
        let r0 = [-x, -y, -1.0, 0.0, 0.0, 0.0, u * x, u * y, u];
        let r1 = [0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y, v];
        for c in 0..9 {
            a[(2 * k, c)] = r0[c];
            a[(2 * k + 1, c)] = r1[c];
        }
    }
    let svd = a.svd(false, true);
    let vt = svd.v_t.ok_or(HomographyError::Degenerate)?;
    let sv = &svd.singular_values;
    let (kmin, _) = sv
        .iter()
        .enumerate()
        .fold((0, f64::MAX), |b, (k, &v)| if v < b.1 { (k, v) } else { b });
    // The second smallest singular value must stand clear of zero, else the fit is ambiguous.
    let mut sorted: Vec<f64> = sv.iter().copied().collect();
    sorted.sort_by(f64::total_cmp);
    if sorted
        .get(1)
        .is_none_or(|&s2| s2 < 1e-6 * sorted.last().copied().unwrap_or(1.0))
    {
        return Err(HomographyError::Degenerate);
    }
    let h = Matrix3::from_fn(|r, c| vt[(kmin, 3 * r + c)]);
    let tdi = td.try_inverse().ok_or(HomographyError::Degenerate)?;
    let hm = tdi * h * ts;
    let scale = hm[(2, 2)];
    let hm = if scale.abs() > 1e-300 {
        hm / scale
    } else {
        hm / hm.norm()
    };
    if hm.iter().any(|v| !v.is_finite()) {
        return Err(HomographyError::Degenerate);
    }
    Ok(Homography(hm))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_homography() {
        let h = Matrix3::new(1.2, 0.1, 30.0, -0.05, 0.9, 12.0, 1e-3, -2e-3, 1.0);
        let hh = Homography(h);
        let src: Vec<[f64; 2]> = (0..20).map(|k| [(k % 5) as f64 * 10.0, (k / 5) as f64 * 7.0]).collect();
        let dst: Vec<[f64; 2]> = src.iter().map(|&p| hh.apply(p).unwrap()).collect();
        let fit = fit_homography(&src, &dst).unwrap();
        for (s, d) in src.iter().zip(&dst) {
            let p = fit.apply(*s).unwrap();
            assert!((p[0] - d[0]).abs() < 1e-8 && (p[1] - d[1]).abs() < 1e-8);
        }
    }

    #[test]
    fn collinear_points_are_degenerate() {
        let src: Vec<[f64; 2]> = (0..6).map(|k| [k as f64, 2.0 * k as f64]).collect();
        assert!(fit_homography(&src, &src).is_err());
        assert!(fit_homography(&src[..3], &src[..3]).is_err());
    }
}
