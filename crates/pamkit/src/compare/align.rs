//! The time offset that best aligns a measured series with a simulated one.
//!
//! **Convention:** an offset τ means *measured(t) ≈ simulated(t − τ)*: the simulated series is
//! linearly interpolated at the measured sample times minus τ, so a positive τ is a measured
//! log that runs late (its events come τ after the simulation's).
//!
//! The cost of an offset is the sum over channels of the mean squared error over the measured
//! samples that fall inside the shifted simulated series (leaving out samples without a value,
//! NaN, on either side), each channel's error divided by its
//! scale (the simulated channel's range), so kPa and rad weigh alike. Offsets are searched on a
//! grid over [−max, +max] with a step no coarser than the given one (the finer sample interval),
//! then refined by golden-section search within one grid step either side of the best grid
//! point, to a millionth of a step. An offset counts only if the two series overlap by at least
//! the required time, so the search cannot win by sliding them apart.

/// One compared channel: its measured and simulated values (on their own series' times) and
/// the scale its errors are divided by in the alignment cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channel<'a> {
    /// Measured values, one per measured time.
    pub measured: &'a [f64],
    /// Simulated values, one per simulated time.
    pub simulated: &'a [f64],
    /// The error scale (positive), in the channel's unit.
    pub scale: f64,
}

/// The two time axes and the channels to align.
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment<'a> {
    /// Measured sample times, s, strictly increasing.
    pub measured_time: &'a [f64],
    /// Simulated sample times, s, strictly increasing, at least two.
    pub simulated_time: &'a [f64],
    /// The channels, each with values on both time axes.
    pub channels: Vec<Channel<'a>>,
}

/// Where one measured sample falls on the shifted simulated series: between simulated samples
/// `simulated` and `simulated + 1`, at fraction `weight` of the way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knot {
    /// The measured sample's index.
    pub measured: usize,
    /// The simulated sample at or before it.
    pub simulated: usize,
    /// How far towards the next simulated sample, in [0, 1].
    pub weight: f64,
}

impl Knot {
    /// The simulated values `y` linearly interpolated at this knot (a knot on a sample takes
    /// that sample alone, so a neighbour without a value, NaN, does not spoil it); NaN if `y`
    /// is too short.
    pub fn value(&self, y: &[f64]) -> f64 {
        let at = |i: usize| y.get(i).copied().unwrap_or(f64::NAN);
        let (a, b) = (at(self.simulated), at(self.simulated + 1));
        match self.weight {
            0.0 => a,
            1.0 => b,
            w => a + w * (b - a),
        }
    }
}

/// `y(t)` linearly interpolated at `at`, or `None` outside `[t[0], t[last]]` (or with fewer
/// than two samples). `t` must be strictly increasing.
pub fn interpolate(t: &[f64], y: &[f64], at: f64) -> Option<f64> {
    let (&first, &last) = (t.first()?, t.last()?);
    if t.len() < 2 || y.len() != t.len() || !(first..=last).contains(&at) {
        return None;
    }
    let j = t.partition_point(|&x| x <= at).clamp(1, t.len() - 1) - 1;
    let knot = Knot {
        measured: 0,
        simulated: j,
        weight: (at - t[j]) / (t[j + 1] - t[j]),
    };
    Some(knot.value(y))
}

/// The knots of every measured sample `measured_time[i]` whose shifted time
/// `measured_time[i] − tau` lies inside the simulated times, in order, into `out` (cleared
/// first). One pass over both axes.
pub fn knots(measured_time: &[f64], simulated_time: &[f64], tau: f64, out: &mut Vec<Knot>) {
    out.clear();
    let n = simulated_time.len();
    let (Some(&first), Some(&last)) = (simulated_time.first(), simulated_time.last()) else {
        return;
    };
    if n < 2 {
        return;
    }
    let start = measured_time.partition_point(|&t| t - tau < first);
    let mut j = 0;
    for (i, &t) in measured_time.iter().enumerate().skip(start) {
        let q = t - tau;
        if q > last {
            break;
        }
        while j + 2 < n && simulated_time[j + 1] <= q {
            j += 1;
        }
        let weight = ((q - simulated_time[j]) / (simulated_time[j + 1] - simulated_time[j])).clamp(0.0, 1.0);
        out.push(Knot {
            measured: i,
            simulated: j,
            weight,
        });
    }
}

/// What the search is allowed to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Search {
    /// The largest offset tried either way, s (non-negative).
    pub max_offset: f64,
    /// The coarsest grid step allowed, s (positive): the finer of the two sample intervals.
    pub step: f64,
    /// The least time the two series must overlap at an offset for it to count, s.
    pub min_overlap: f64,
}

/// The most grid points a search may evaluate.
pub const MAX_GRID_POINTS: usize = 1_000_001;

/// The best offset found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OffsetFit {
    /// The offset τ, s: measured(t) ≈ simulated(t − τ).
    pub offset: f64,
    /// The normalised cost at τ (sum over channels of mean squared error / scale²).
    pub cost: f64,
    /// The measured samples used at τ.
    pub samples: usize,
    /// How long the two series overlap at τ, s.
    pub overlap: f64,
    /// The grid step used, s.
    pub step: f64,
    /// The number of grid points evaluated.
    pub grid_points: usize,
    /// Whether the best grid point is an end of the grid (the true offset may lie beyond it).
    pub at_edge: bool,
}

impl Alignment<'_> {
    /// How long the measured series and the simulated one shifted by `tau` overlap, s
    /// (negative when they do not).
    pub fn overlap(&self, tau: f64) -> f64 {
        let (Some(m0), Some(m1), Some(s0), Some(s1)) = (
            self.measured_time.first(),
            self.measured_time.last(),
            self.simulated_time.first(),
            self.simulated_time.last(),
        ) else {
            return f64::NEG_INFINITY;
        };
        m1.min(s1 + tau) - m0.max(s0 + tau)
    }

    /// The normalised cost at `tau` and the number of measured samples inside the shifted
    /// simulated series, or `None` when there is none. Each channel's mean is over its samples
    /// with a value on both sides (NaN is no value). `buf` is scratch.
    pub fn cost(&self, tau: f64, buf: &mut Vec<Knot>) -> Option<(f64, usize)> {
        knots(self.measured_time, self.simulated_time, tau, buf);
        if buf.is_empty() {
            return None;
        }
        let mut total = 0.0;
        for c in &self.channels {
            let (sum, n) = buf.iter().fold((0.0, 0usize), |(sum, n), k| {
                let m = c.measured.get(k.measured).copied().unwrap_or(f64::NAN);
                let e = (m - k.value(c.simulated)) / c.scale;
                if e.is_finite() { (sum + e * e, n + 1) } else { (sum, n) }
            });
            if n > 0 {
                total += sum / n as f64;
            }
        }
        Some((total, buf.len()))
    }

    /// The cost at `tau` if the offset is allowed (enough overlap, at least two samples).
    fn feasible_cost(&self, tau: f64, min_overlap: f64, buf: &mut Vec<Knot>) -> Option<(f64, usize)> {
        if self.overlap(tau) < min_overlap {
            return None;
        }
        self.cost(tau, buf).filter(|&(_, n)| n >= 2)
    }

    /// The offset with the least cost (see the module docs), or why there is none.
    pub fn best_offset(&self, search: &Search) -> Result<OffsetFit, String> {
        let max = search.max_offset;
        if !(max.is_finite() && max >= 0.0) {
            return Err(format!("largest offset {max} s: expected a finite, non-negative time"));
        }
        if !(search.step.is_finite() && search.step > 0.0) {
            return Err(format!("grid step {} s: expected a positive time", search.step));
        }
        let half = (max / search.step).ceil();
        if 2.0 * half + 1.0 > MAX_GRID_POINTS as f64 {
            return Err(format!(
                "searching ±{:.1} ms in steps of {:.4} ms would take {:.0} evaluations, more than {MAX_GRID_POINTS}: search a smaller offset range",
                max * 1e3,
                search.step * 1e3,
                2.0 * half + 1.0
            ));
        }
        let half = half as usize;
        let step = if half == 0 { search.step } else { max / half as f64 };
        let mut buf = Vec::new();
        let mut best: Option<(usize, f64, f64, usize)> = None;
        for g in 0..=2 * half {
            let tau = (g as f64 - half as f64) * step;
            // Ties (a constant channel fits every offset) go to the offset nearest zero.
            if let Some((cost, n)) = self.feasible_cost(tau, search.min_overlap, &mut buf)
                && best.is_none_or(|(_, t, c, _)| cost < c || (cost == c && tau.abs() < t.abs()))
            {
                best = Some((g, tau, cost, n));
            }
        }
        let Some((g, mut tau, mut cost, mut samples)) = best else {
            return Err(format!(
                "no offset within ±{:.1} ms overlaps the two series by at least {:.1} ms (half of the shorter one): search a wider offset range or check the time columns",
                max * 1e3,
                search.min_overlap * 1e3
            ));
        };
        if half > 0 {
            let (lo, hi) = ((tau - step).max(-max), (tau + step).min(max));
            let mut f = |t: f64| {
                self.feasible_cost(t, search.min_overlap, &mut buf)
                    .map_or(f64::INFINITY, |(c, _)| c)
            };
            let (t, c) = crate::golden::golden_min(&mut f, lo, hi, step * 1e-6);
            if c < cost
                && let Some((c, n)) = self.feasible_cost(t, search.min_overlap, &mut buf)
            {
                (tau, cost, samples) = (t, c, n);
            }
        }
        Ok(OffsetFit {
            offset: tau,
            cost,
            samples,
            overlap: self.overlap(tau),
            step,
            grid_points: 2 * half + 1,
            at_edge: half > 0 && (g == 0 || g == 2 * half),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn linear_interpolation_is_exact_on_a_linear_signal() {
        // Uneven simulated times: interpolation must reproduce 3 − 2t anywhere inside them.
        let t = [0.0, 0.1, 0.15, 0.4, 0.41, 1.0];
        let y: Vec<f64> = t.iter().map(|t| 3.0 - 2.0 * t).collect();
        for at in [0.0, 0.05, 0.1, 0.123, 0.405, 0.99, 1.0] {
            let v = interpolate(&t, &y, at).unwrap();
            assert!((v - (3.0 - 2.0 * at)).abs() < 1e-15, "at {at}: {v}");
        }
        assert_eq!(interpolate(&t, &y, -1e-9), None);
        assert_eq!(interpolate(&t, &y, 1.0 + 1e-9), None);
        assert_eq!(interpolate(&t[..1], &y[..1], 0.0), None);
        // The knots of shifted measured samples give the same values.
        let tm: Vec<f64> = (0..40).map(|i| 0.03 * f64::from(i)).collect();
        let mut k = Vec::new();
        knots(&tm, &t, 0.2, &mut k);
        assert_eq!(k.first().map(|k| k.measured), Some(7), "0.21 − 0.2 is the first inside");
        assert_eq!(k.last().map(|k| k.measured), Some(40 - 1), "1.17 − 0.2 is inside");
        for knot in &k {
            let q = tm[knot.measured] - 0.2;
            assert!((knot.value(&y) - (3.0 - 2.0 * q)).abs() < 1e-14);
        }
    }

    /// A pressure-like test signal: a smooth rise, a bump and a slow wave.
    fn signal(t: f64) -> f64 {
        let rise = if t > 0.05 {
            1.0 - (-(t - 0.05) / 0.04).exp()
        } else {
            0.0
        };
        300.0 * rise + 40.0 * (-((t - 0.3) / 0.03).powi(2)).exp() + 10.0 * (9.0 * t).sin()
    }

    #[test]
    fn a_shift_of_37_ms_in_noise_is_recovered_to_a_tenth_of_a_sample() {
        // Simulated at 1 ms; measured on its own clock at 1.3 ms from 0.45 ms, 37 ms late, with
        // ±2 kPa of uniform noise.
        let ts: Vec<f64> = (0..=600).map(|i| 1e-3 * f64::from(i)).collect();
        let ys: Vec<f64> = ts.iter().map(|&t| signal(t)).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(37);
        let tm: Vec<f64> = (0..450).map(|i| 0.45e-3 + 1.3e-3 * f64::from(i)).collect();
        let ym: Vec<f64> = tm
            .iter()
            .map(|&t| signal(t - 0.037) + rng.random_range(-2.0..2.0))
            .collect();
        let al = Alignment {
            measured_time: &tm,
            simulated_time: &ts,
            channels: vec![Channel {
                measured: &ym,
                simulated: &ys,
                scale: 300.0,
            }],
        };
        let search = Search {
            max_offset: 0.2,
            step: 1e-3,
            min_overlap: 0.5 * 0.5847,
        };
        let fit = al.best_offset(&search).unwrap();
        assert!((fit.offset - 0.037).abs() < 0.1e-3, "offset {} ms", fit.offset * 1e3);
        assert_eq!(fit.grid_points, 401);
        assert!(!fit.at_edge);
        assert!(fit.samples > 400, "{}", fit.samples);
    }

    #[test]
    fn identical_series_align_at_exactly_zero() {
        let t: Vec<f64> = (0..300).map(|i| 1e-3 * f64::from(i)).collect();
        let y: Vec<f64> = t.iter().map(|&t| signal(t)).collect();
        let al = Alignment {
            measured_time: &t,
            simulated_time: &t,
            channels: vec![Channel {
                measured: &y,
                simulated: &y,
                scale: 300.0,
            }],
        };
        let fit = al
            .best_offset(&Search {
                max_offset: 0.05,
                step: 1e-3,
                min_overlap: 0.15,
            })
            .unwrap();
        assert_eq!((fit.offset, fit.cost, fit.samples), (0.0, 0.0, 300));
    }

    #[test]
    fn a_channel_that_fits_every_offset_leaves_the_offset_at_zero() {
        let t: Vec<f64> = (0..100).map(|i| 1e-3 * f64::from(i)).collect();
        let flat = vec![2.0; 100];
        let al = Alignment {
            measured_time: &t,
            simulated_time: &t,
            channels: vec![Channel {
                measured: &flat,
                simulated: &flat,
                scale: 1.0,
            }],
        };
        let fit = al
            .best_offset(&Search {
                max_offset: 0.02,
                step: 1e-3,
                min_overlap: 0.05,
            })
            .unwrap();
        assert_eq!((fit.offset, fit.cost), (0.0, 0.0));
    }

    #[test]
    fn the_overlap_rule_stops_the_search_sliding_the_series_apart() {
        // The measured series starts 1 s after the simulated one ends: no offset within ±0.2 s
        // overlaps them.
        let ts = [0.0, 0.1, 0.2, 0.3];
        let tm = [1.3, 1.4, 1.5, 1.6];
        let y = [0.0, 1.0, 2.0, 3.0];
        let al = Alignment {
            measured_time: &tm,
            simulated_time: &ts,
            channels: vec![Channel {
                measured: &y,
                simulated: &y,
                scale: 3.0,
            }],
        };
        let e = al
            .best_offset(&Search {
                max_offset: 0.2,
                step: 0.1,
                min_overlap: 0.15,
            })
            .unwrap_err();
        assert!(
            e.contains("no offset within ±200.0 ms") && e.contains("150.0 ms"),
            "{e}"
        );
        // With room to slide, the offset is found, at the end of a 1.3 s search.
        let fit = al
            .best_offset(&Search {
                max_offset: 1.3,
                step: 0.1,
                min_overlap: 0.15,
            })
            .unwrap();
        assert!((fit.offset - 1.3).abs() < 1e-9 && fit.at_edge, "{fit:?}");
        let e = al
            .best_offset(&Search {
                max_offset: 1e3,
                step: 1e-6,
                min_overlap: 0.15,
            })
            .unwrap_err();
        assert!(e.contains("more than"), "{e}");
    }
}
