//! Golden-section search of a unimodal function on an interval, for the one-dimensional
//! refinements that need no derivative: a time offset between two logs, a flight's top.

/// Golden-section search for the least `f` on `[a, b]`, to an interval shorter than `tol`
/// (at most 200 halvings): the point and its value.
pub fn golden_min(f: &mut impl FnMut(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> (f64, f64) {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..200 {
        if b - a <= tol {
            break;
        }
        if fc <= fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    if fc <= fd { (c, fc) } else { (d, fd) }
}

#[cfg(test)]
mod tests {
    #[test]
    fn finds_the_least_point_of_a_parabola_and_the_end_of_a_monotonic_function() {
        // Near its least point f is flat to round-off: the point is found to about √ε (1.5e-8),
        // its value to ε.
        let (x, f) = super::golden_min(&mut |x: f64| (x - 0.3).powi(2) + 2.0, -1.0, 2.0, 1e-10);
        assert!((x - 0.3).abs() < 1e-7 && (f - 2.0).abs() < 1e-15, "{x} {f}");
        let (x, _) = super::golden_min(&mut |x: f64| -x, 0.0, 1.0, 1e-10);
        assert!(x > 1.0 - 1e-9, "{x}");
    }
}
