//! The close-time sweep the landing examples take from their command line: first, last and step
//! in ms (arguments 1–3, each with its default), as close times in s.

/// Close times from `first` to `last` ms in steps of `step` ms (command-line arguments 1–3 when
/// given), s; an error names a bad range.
pub fn close_times(first: f64, last: f64, step: f64) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    let arg = |i: usize, default: f64| std::env::args().nth(i).map_or(Ok(default), |s| s.parse::<f64>());
    let (first, last, step) = (arg(1, first)? * 1e-3, arg(2, last)? * 1e-3, arg(3, step)? * 1e-3);
    if !(first > 0.0 && last >= first && step > 0.0) {
        return Err(
            format!("close times {first}–{last} s in steps of {step} s: expected 0 < first ≤ last, step > 0").into(),
        );
    }
    Ok((0..=((last - first) / step).round() as usize)
        .map(|k| first + step * k as f64)
        .collect())
}
