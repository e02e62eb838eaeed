//! Tick placement (1-2-5 steps on linear axes, decades on log axes) and tick label text.

/// Exact-as-possible `10^k` (the nearest double to the decimal power).
pub(crate) fn pow10(k: i32) -> f64 {
    if k >= 0 { 10f64.powi(k) } else { 1.0 / 10f64.powi(-k) }
}

/// `mantissa * 10^k`, rounded once (so `3 * 10^-1` is the double nearest 0.3).
fn scaled(mantissa: f64, k: i32) -> f64 {
    if k >= 0 {
        mantissa * 10f64.powi(k)
    } else {
        mantissa / 10f64.powi(-k)
    }
}

/// `(lo, hi)` ordered, and widened if it is (nearly) a single value: by 10 % of the value, or by 1
/// around zero.
pub(crate) fn pad_degenerate(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    let mag = lo.abs().max(hi.abs());
    if hi - lo > mag * 1e-12 {
        return (lo, hi);
    }
    let c = 0.5 * (lo + hi);
    let d = if mag == 0.0 { 1.0 } else { 0.1 * mag };
    (c - d, c + d)
}

/// Linear ticks as found by [`nice_ticks_step`]: the values and the step `m * 10^k`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LinearTicks {
    pub values: Vec<f64>,
    pub step: f64,
    /// The decimal exponent `k` of the step.
    pub exp: i32,
}

/// Ticks at multiples of a step `m * 10^k` (`m` in 1, 2, 5) that cover `[lo, hi]`: the first tick is
/// at or below `lo`, the last at or above `hi`. Of the steps that give between 4 and 10 ticks (the
/// band is widened to include `target`), the one whose tick count is closest to `target` wins; on a
/// tie the larger step. A degenerate range (nearly a single value) is widened first, by 10 % of the
/// value or by 1 around zero. Returns an empty list for non-finite input.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    nice_ticks_step(lo, hi, target, true)
        .map(|t| t.values)
        .unwrap_or_default()
}

/// [`nice_ticks`] with the chosen step. With `covering` false the ticks are the multiples inside
/// `[lo, hi]` instead (for an axis that keeps its range), and their count is what is matched to
/// `target`.
pub(crate) fn nice_ticks_step(lo: f64, hi: f64, target: usize, covering: bool) -> Option<LinearTicks> {
    if !lo.is_finite() || !hi.is_finite() {
        return None;
    }
    let (lo, hi) = pad_degenerate(lo, hi);
    let range = hi - lo;
    if !range.is_finite() || range <= 0.0 {
        return None;
    }
    let target = target.max(2);
    let (band_lo, band_hi) = (4.min(target), 10.max(target));
    let base = range.log10().floor() as i32;
    // (score, k, m, first index, last index)
    let mut best: Option<(usize, i32, u32, f64, f64)> = None;
    for k in (base - 3)..=(base + 1) {
        for m in [1u32, 2, 5] {
            let step = scaled(f64::from(m), k);
            let (i0, i1) = if covering {
                ((lo / step + 1e-9).floor(), (hi / step - 1e-9).ceil())
            } else {
                ((lo / step - 1e-9).ceil(), (hi / step + 1e-9).floor())
            };
            let n = i1 - i0 + 1.0;
            if n > 10_000.0 || n < if covering { 2.0 } else { 1.0 } {
                continue;
            }
            let n = n as usize;
            let penalty = if (band_lo..=band_hi).contains(&n) { 0 } else { 1_000_000 };
            let score = penalty + n.abs_diff(target);
            // ties: the larger step for covering ticks (less empty axis), the smaller inside
            if best.is_none_or(|b| if covering { score <= b.0 } else { score < b.0 }) {
                best = Some((score, k, m, i0, i1));
            }
        }
    }
    let (_, k, m, i0, i1) = best?;
    let (i0, i1) = (i0 as i64, i1 as i64);
    let values = (i0..=i1).map(|i| scaled((i * i64::from(m)) as f64, k)).collect();
    Some(LinearTicks {
        values,
        step: scaled(f64::from(m), k),
        exp: k,
    })
}

/// Decade ticks for a log axis over `[lo, hi]` (order does not matter): the powers of ten inside
/// the range (major) and the multiples 2..9 of powers of ten inside it (minor). Empty lists when
/// `lo` or `hi` is not positive and finite.
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    if lo.is_nan() || lo <= 0.0 || !hi.is_finite() {
        return (Vec::new(), Vec::new());
    }
    let (l0, l1) = (lo.log10(), hi.log10());
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let k0 = (l0 - 1e-9).ceil() as i32;
    let k1 = (l1 + 1e-9).floor() as i32;
    let major: Vec<f64> = (k0..=k1).map(pow10).filter(|&v| inside(v)).collect();
    let mut minor = Vec::new();
    for k in (l0.floor() as i32)..=(l1.floor() as i32) {
        for m in 2..=9 {
            let v = scaled(f64::from(m), k);
            if inside(v) {
                minor.push(v);
            }
        }
    }
    (major, minor)
}

/// Replaces ASCII hyphen-minus by a typographic minus sign.
fn typographic_minus(s: String) -> String {
    if s.contains('-') { s.replace('-', "\u{2212}") } else { s }
}

/// Label of a linear tick `v` on an axis with step exponent `exp` whose largest label magnitude is
/// `max_abs`: plain decimals with as many digits as the step needs, scientific (`1.5e6`) when the
/// values are very large or very small.
pub(crate) fn fmt_linear(v: f64, step: f64, exp: i32, max_abs: f64) -> String {
    if v.abs() < 0.5 * step.abs() {
        return "0".to_string();
    }
    if !(1e-3..1e6).contains(&max_abs) {
        let e = v.abs().log10().floor() as i32;
        let digits = (e - exp).max(0) as usize;
        let s = format!("{:.*e}", digits, v);
        let s = match s.split_once('e') {
            Some((mant, ex)) if mant.contains('.') => {
                format!("{}e{}", mant.trim_end_matches('0').trim_end_matches('.'), ex)
            }
            _ => s,
        };
        return typographic_minus(s);
    }
    let decimals = (-exp).max(0) as usize;
    typographic_minus(format!("{:.*}", decimals, v))
}

/// Label of a log-axis tick `v = m * 10^k`: plain for 0.001 ..= 10000, else `1e5` / `2e-4` style.
pub(crate) fn fmt_log(v: f64) -> String {
    if v.is_nan() || v <= 0.0 || v.is_infinite() {
        return String::new();
    }
    let k = (v.log10() + 1e-9).floor() as i32;
    let m = v / pow10(k);
    if (-3..=4).contains(&k) {
        // enough decimals for the mantissa digit (ticks are 1..9 times a power of ten)
        let decimals = (-k).max(0) as usize;
        let s = format!("{:.*}", decimals, v);
        return s;
    }
    let mr = m.round();
    let s = if (m - mr).abs() < 1e-6 {
        if mr == 1.0 {
            format!("1e{k}")
        } else {
            format!("{mr}e{k}")
        }
    } else {
        format!("{:.1e}", v)
    };
    typographic_minus(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (64-bit LCG) for test ranges.
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn is_125(step: f64) -> bool {
        let k = step.log10().floor();
        let m = step / 10f64.powf(k);
        [1.0, 2.0, 5.0, 10.0].iter().any(|c| (m - c).abs() < 1e-6)
    }

    /// The 1-2-5 step nearest to a (rounded) tick difference.
    fn nearest_125(d: f64) -> f64 {
        let k = d.log10().floor() as i32;
        let m = d / 10f64.powi(k);
        let c = [1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .min_by(|a, b| (m - a).abs().total_cmp(&(m - b).abs()))
            .unwrap();
        scaled(c, k)
    }

    #[test]
    fn nice_ticks_are_125_multiples_covering_the_range() {
        let mut rng = Lcg(42);
        for case in 0..5000 {
            let scale = 10f64.powf(rng.next() * 16.0 - 8.0);
            let a = (rng.next() * 2.0 - 1.0) * scale * 10f64.powf(rng.next() * 3.0);
            let width = scale * (0.01 + rng.next() * 10.0);
            let (lo, hi) = if case % 2 == 0 { (a, a + width) } else { (a + width, a) };
            let t = nice_ticks(lo, hi, 6);
            let (lo, hi) = (lo.min(hi), lo.max(hi));
            assert!((4..=10).contains(&t.len()), "{lo} {hi}: {} ticks {t:?}", t.len());
            let step = nearest_125(t[1] - t[0]);
            assert!(is_125(t[1] - t[0]), "{lo} {hi}: step {}", t[1] - t[0]);
            let tol = step * 1e-6;
            assert!(t[0] <= lo + tol && *t.last().unwrap() >= hi - tol, "{lo} {hi}: {t:?}");
            // covering, not more: the ticks just outside are not needed
            assert!(t[1] > lo - tol && t[t.len() - 2] < hi + tol, "{lo} {hi}: {t:?}");
            for w in t.windows(2) {
                assert!(((w[1] - w[0]) - step).abs() <= tol.max(w[1].abs() * 1e-12), "{t:?}");
            }
            for v in &t {
                let q = v / step;
                assert!(
                    (q - q.round()).abs() < 1e-6 + 1e-9 * q.abs(),
                    "{v} not a multiple of {step}"
                );
            }
        }
    }

    #[test]
    fn inside_ticks_stay_inside() {
        let mut rng = Lcg(7);
        for _ in 0..3000 {
            let scale = 10f64.powf(rng.next() * 12.0 - 6.0);
            let lo = (rng.next() * 2.0 - 1.0) * scale * 5.0;
            let hi = lo + scale * (0.01 + rng.next() * 10.0);
            let t = nice_ticks_step(lo, hi, 6, false).unwrap();
            assert!((4..=11).contains(&t.values.len()), "{lo} {hi}: {:?}", t.values);
            let tol = t.step * 1e-6;
            assert!(
                t.values[0] >= lo - tol && *t.values.last().unwrap() <= hi + tol,
                "{lo} {hi}: {:?}",
                t.values
            );
            assert!(is_125(t.step));
        }
        let t = nice_ticks_step(3.5, 17.9, 6, false).unwrap();
        assert_eq!(t.values, vec![4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0]);
    }

    #[test]
    fn nice_ticks_known_ranges() {
        assert_eq!(nice_ticks(0.0, 1.0, 6), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        assert_eq!(nice_ticks(0.0, 10.0, 6), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert_eq!(nice_ticks(-3.0, 7.2, 6), vec![-4.0, -2.0, 0.0, 2.0, 4.0, 6.0, 8.0]);
        assert_eq!(nice_ticks(0.0, 0.3, 6), vec![0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3]);
        // degenerate ranges are padded, not a panic or a single tick
        let t = nice_ticks(5.0, 5.0, 6);
        assert!(t.len() >= 4 && t[0] <= 4.5 && *t.last().unwrap() >= 5.5, "{t:?}");
        assert!(nice_ticks(0.0, 0.0, 6).len() >= 4);
        assert!(nice_ticks(f64::NAN, 1.0, 6).is_empty());
        assert!(nice_ticks(0.0, f64::INFINITY, 6).is_empty());
    }

    #[test]
    fn log_ticks_decades() {
        let (major, minor) = log_ticks(3.0, 20000.0);
        assert_eq!(major, vec![10.0, 100.0, 1000.0, 10000.0]);
        assert_eq!(minor.first(), Some(&3.0));
        assert_eq!(minor.last(), Some(&20000.0));
        assert_eq!(minor.len(), 7 + 8 * 3 + 1);
        assert!(minor.iter().all(|v| !major.contains(v)));
        let (major, _) = log_ticks(0.001, 1.0);
        assert_eq!(major, vec![0.001, 0.01, 0.1, 1.0]);
        assert_eq!(log_ticks(0.0, 10.0), (vec![], vec![]));
        assert_eq!(log_ticks(20000.0, 3.0).0.len(), 4);
    }

    #[test]
    fn labels() {
        assert_eq!(fmt_linear(0.2, 0.2, -1, 1.0), "0.2");
        assert_eq!(fmt_linear(1.0, 0.2, -1, 1.0), "1.0");
        assert_eq!(fmt_linear(-2.0, 2.0, 0, 8.0), "\u{2212}2");
        assert_eq!(fmt_linear(1e-17, 0.1, -1, 1.0), "0");
        assert_eq!(fmt_linear(1.5e6, 5e5, 5, 3e6), "1.5e6");
        assert_eq!(fmt_linear(2e-5, 1e-5, -5, 5e-5), "2e-5".replace('-', "\u{2212}"));
        assert_eq!(fmt_log(10.0), "10");
        assert_eq!(fmt_log(10000.0), "10000");
        assert_eq!(fmt_log(0.01), "0.01");
        assert_eq!(fmt_log(1e5), "1e5");
        assert_eq!(fmt_log(2e6), "2e6");
        assert_eq!(fmt_log(1e-6), "1e\u{2212}6");
    }
}
