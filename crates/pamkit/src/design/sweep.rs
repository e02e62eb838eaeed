//! Parameter sweeps: grids over bounded variables, deterministic parallel evaluation, and
//! contiguous shards so one large sweep can be split across processes or machines.

use std::ops::Range;

use rayon::prelude::*;

use super::pso::Bound;

/// Why a sweep request is unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// Shard `index` of `count` does not exist (count must be ≥ 1 and index < count).
    #[error("bad shard {index} of {count}: need count >= 1 and a 0-based index below count")]
    BadShard {
        /// Requested 0-based shard index.
        index: usize,
        /// Requested number of shards.
        count: usize,
    },
}

/// `n` points from `b.lo` to `b.hi`, spaced linearly or in log10 as the bound says; the ends
/// are exact, `n = 1` gives `[lo]` and `n = 0` an empty grid.
pub fn grid_1d(b: &Bound, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![b.lo],
        _ => (0..n).map(|i| b.from_unit(i as f64 / (n - 1) as f64)).collect(),
    }
}

/// The Cartesian product of per-variable grids, first variable varying slowest, one `Vec`
/// per point; no axes give one empty point, and any empty axis gives no points.
pub fn grid(axes: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let total = axes
        .iter()
        .try_fold(1usize, |acc, a| acc.checked_mul(a.len()))
        // A product beyond usize cannot be stored anyway; only the preallocation is skipped.
        .unwrap_or(0);
    let mut points = Vec::with_capacity(total);
    let mut digits = vec![0usize; axes.len()];
    for _ in 0..total {
        points.push(digits.iter().zip(axes).map(|(&j, a)| a[j]).collect());
        // Odometer increment, last variable fastest.
        for d in (0..axes.len()).rev() {
            digits[d] += 1;
            if digits[d] < axes[d].len() {
                break;
            }
            digits[d] = 0;
        }
    }
    points
}

/// Evaluates `f(scratch, point)` for every point in parallel, returning the results in input
/// order; `init` makes one scratch value per rayon worker job (not per point), so the result
/// is the same for any thread count when `f` is deterministic.
pub fn evaluate_all<T: Send, W: Send, I: Fn() -> W + Sync, F: Fn(&mut W, &[f64]) -> T + Sync>(
    points: &[Vec<f64>],
    init: &I,
    f: &F,
) -> Vec<T> {
    points.par_iter().map_init(init, |w, p| f(w, p)).collect()
}

/// The index range of shard `i` of `n` (0-based) over `len` items: contiguous, in order,
/// sizes differing by at most one (earlier shards take the extra items), and together
/// covering `0..len` exactly once.
pub fn shard_range(len: usize, i: usize, n: usize) -> Result<Range<usize>, SweepError> {
    if n == 0 || i >= n {
        return Err(SweepError::BadShard { index: i, count: n });
    }
    let (base, extra) = (len / n, len % n);
    let start = i * base + i.min(extra);
    let size = base + usize::from(i < extra);
    Ok(start..start + size)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn grid_1d_linear_endpoints() {
        let b = Bound::linear(-1.0, 3.0);
        assert_eq!(grid_1d(&b, 5), vec![-1.0, 0.0, 1.0, 2.0, 3.0]);
        assert_eq!(grid_1d(&b, 1), vec![-1.0]);
        assert!(grid_1d(&b, 0).is_empty());
        let g = grid_1d(&Bound::linear(0.1, 0.7), 7);
        assert_eq!((g[0], g[6]), (0.1, 0.7));
        assert!(g.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn grid_1d_log_spacing() {
        let g = grid_1d(&Bound::log(10.0, 10_000.0), 4);
        let want = [10.0, 100.0, 1000.0, 10_000.0];
        assert_eq!(g.len(), 4);
        for (x, w) in g.iter().zip(want) {
            assert!(((x - w) / w).abs() < 1e-12, "{x} vs {w}");
        }
        assert_eq!((g[0], g[3]), (10.0, 10_000.0));
        let g = grid_1d(&Bound::log(1e3, 1e6), 31);
        let ratios: Vec<f64> = g.windows(2).map(|w| w[1] / w[0]).collect();
        assert!(ratios.iter().all(|r| (r / ratios[0] - 1.0).abs() < 1e-12));
    }

    #[test]
    fn grid_first_axis_slowest() {
        let axes = vec![vec![1.0, 2.0], vec![10.0, 20.0, 30.0]];
        let g = grid(&axes);
        let want: Vec<Vec<f64>> = vec![
            vec![1.0, 10.0],
            vec![1.0, 20.0],
            vec![1.0, 30.0],
            vec![2.0, 10.0],
            vec![2.0, 20.0],
            vec![2.0, 30.0],
        ];
        assert_eq!(g, want);
        let three = grid(&[vec![0.0, 1.0], vec![0.0, 1.0], vec![5.0]]);
        assert_eq!(three.len(), 4);
        assert_eq!(three[1], vec![0.0, 1.0, 5.0]);
        assert_eq!(three[2], vec![1.0, 0.0, 5.0]);
        assert_eq!(grid(&[]), vec![Vec::<f64>::new()]);
        assert!(grid(&[vec![1.0], vec![]]).is_empty());
    }

    #[test]
    fn evaluate_all_in_order_on_any_thread_count() {
        let axes = vec![
            grid_1d(&Bound::linear(-1.0, 1.0), 37),
            grid_1d(&Bound::log(1.0, 1e3), 29),
        ];
        let points = grid(&axes);
        let inits = AtomicUsize::new(0);
        let init = || {
            inits.fetch_add(1, Ordering::Relaxed);
            vec![0.0f64; 8]
        };
        let f = |w: &mut Vec<f64>, x: &[f64]| {
            w[0] = x[0].sin() * x[1].ln();
            (w[0], x.to_vec())
        };
        let on = |n: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
            pool.install(|| evaluate_all(&points, &init, &f))
        };
        let (a, b) = (on(1), on(2));
        assert_eq!(a, b);
        assert_eq!(a.len(), points.len());
        for (r, p) in a.iter().zip(&points) {
            assert_eq!(&r.1, p);
            assert_eq!(r.0, p[0].sin() * p[1].ln());
        }
        assert!(inits.load(Ordering::Relaxed) < points.len() / 4);
        assert!(evaluate_all(&[], &init, &f).is_empty());
    }

    #[test]
    fn shards_cover_everything_once() {
        for len in [0, 1, 2, 3, 7, 10, 99, 100, 101, 1000, 250_001] {
            for n in [1, 2, 3, 4, 7, 10, 64, 101, 1001] {
                let mut next = 0;
                let (mut min, mut max) = (usize::MAX, 0);
                for i in 0..n {
                    let r = shard_range(len, i, n).unwrap();
                    assert_eq!(r.start, next, "len {len}, shard {i}/{n}");
                    next = r.end;
                    min = min.min(r.len());
                    max = max.max(r.len());
                }
                assert_eq!(next, len);
                assert!(max - min <= 1, "len {len}, n {n}: sizes {min}..{max}");
            }
        }
        assert_eq!(shard_range(10, 0, 3).unwrap(), 0..4);
        assert_eq!(shard_range(10, 1, 3).unwrap(), 4..7);
        assert_eq!(shard_range(10, 2, 3).unwrap(), 7..10);
    }

    #[test]
    fn bad_shards_are_errors() {
        assert_eq!(shard_range(10, 0, 0), Err(SweepError::BadShard { index: 0, count: 0 }));
        assert_eq!(shard_range(10, 3, 3), Err(SweepError::BadShard { index: 3, count: 3 }));
        assert_eq!(shard_range(0, 5, 2), Err(SweepError::BadShard { index: 5, count: 2 }));
        let msg = shard_range(10, 4, 2).unwrap_err().to_string();
        assert!(msg.contains("shard 4 of 2"), "{msg}");
    }
}
