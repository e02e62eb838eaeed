//! Bisection for where a rising function crosses a target on an interval, for the searches
//! that simulate at each point: a warm start's close time or delay, a pressure for a torque.

/// Where on `[lo, hi]` a rising function crosses its target, after `steps` halvings of the
/// bracket: `below(x)` says whether `x` lies below the crossing (the function under its target
/// there); the midpoint of the last bracket. The first error of `below` ends the search.
pub fn bisect<E>(
    mut lo: f64,
    mut hi: f64,
    steps: usize,
    below: &mut impl FnMut(f64) -> Result<bool, E>,
) -> Result<f64, E> {
    for _ in 0..steps {
        let mid = 0.5 * (lo + hi);
        if below(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::bisect;

    #[test]
    fn halves_the_bracket_each_step_and_stops_at_the_first_error() {
        // √2 as the crossing of x² = 2 on [1, 2]: 40 halvings leave 2⁻⁴¹ ≈ 4.5e-13.
        let x = bisect(1.0, 2.0, 40, &mut |x: f64| Ok::<_, ()>(x * x < 2.0)).unwrap();
        assert!((x - 2f64.sqrt()).abs() < 5e-13, "{x}");
        // No steps: the bracket's midpoint.
        assert_eq!(bisect(0.0, 1.0, 0, &mut |_| Ok::<_, ()>(true)), Ok(0.5));
        let mut calls = 0;
        let e = bisect(0.0, 1.0, 10, &mut |x| {
            calls += 1;
            if x < 0.3 { Err("failed") } else { Ok(false) }
        });
        assert_eq!((e, calls), (Err("failed"), 2));
    }
}
