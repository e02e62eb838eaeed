//! Adaptive per-phase mesh refinement: where each phase's collocation intervals go.
//!
//! A phase keeps its number of intervals, but their lengths follow the local truncation error
//! of the collocation method on the simulated jump itself. Written into the collocation
//! defects, the simulated (accurate) trajectory leaves a residual `e_i ∝ C_i H_i^{p+1}` on
//! interval i of length `H_i` (p = 2 for the trapezoid, 4 for Hermite–Simpson), so the error
//! density is `ρ_i = e_i^{1/(p+1)} / H_i`; the new intervals each take an equal share of
//! `∫ρ dt` (equidistribution, Betts 2010 §4.7), with ρ floored at a fraction of its mean so no
//! interval grows without bound. After liftoff the legs of the built-in robot swing through
//! full extension at 25 rad/s, and uniform intervals there leave the planned apex centimetres
//! off; equidistributed ones put the knots where the swing is.

use super::assemble::Collocation;
use super::initial::KnotInit;
use crate::plan::factors::rigid::hermite_simpson::defects;

/// The density floor, as a share of the mean density: no interval of a phase of n intervals
/// is longer than `(1 + f)/(f n)` of it, f = `DENSITY_FLOOR`.
const DENSITY_FLOOR: f64 = 0.15;

/// A velocity error of 1 rad/s counts as much as a position error of this many radians (the
/// time over which a rate error becomes an angle error that matters), s.
const RATE_WEIGHT: f64 = 0.05;

/// `n` equal shares of a phase.
pub fn uniform(n: usize) -> Vec<f64> {
    vec![1.0 / n as f64; n]
}

/// Knot-to-knot step shares of a phase from its interval shares: Hermite–Simpson splits each
/// interval at its midpoint knot, the trapezoid's intervals are its steps.
pub fn knot_shares(intervals: &[f64], method: Collocation) -> Vec<f64> {
    match method {
        Collocation::Trapezoidal => intervals.to_vec(),
        Collocation::HermiteSimpson => intervals.iter().flat_map(|&s| [s / 2.0, s / 2.0]).collect(),
    }
}

/// The order of a method's global error.
fn order(method: Collocation) -> i32 {
    match method {
        Collocation::Trapezoidal => 2,
        Collocation::HermiteSimpson => 4,
    }
}

/// The local truncation error of each interval of one phase on the simulated knots `knots`
/// (the phase's own, its first knot included): the largest joint-angle defect and
/// 0.05 s times the largest rate defect of the joints and of the floating root's twist.
pub fn interval_errors(knots: &[KnotInit], method: Collocation) -> Vec<f64> {
    let per = match method {
        Collocation::Trapezoidal => 1,
        Collocation::HermiteSimpson => 2,
    };
    let mut out = Vec::with_capacity(knots.len() / per);
    let mut i = 0;
    while i + per < knots.len() {
        let (a, b) = (&knots[i], &knots[i + per]);
        let m = &knots[i + per / 2];
        let h = b.time - a.time;
        let defect = |x: [f64; 3], d: [f64; 3]| match method {
            Collocation::Trapezoidal => (x[2] - x[0] - 0.5 * h * (d[0] + d[2])).abs(),
            Collocation::HermiteSimpson => defects(x, d, h)[1].abs(),
        };
        let mut e: f64 = 0.0;
        for j in 0..a.rigid.q.len() {
            let q = [a.rigid.q[j], m.rigid.q[j], b.rigid.q[j]];
            let qd = [a.rigid.qd[j], m.rigid.qd[j], b.rigid.qd[j]];
            let qdd = [a.rigid.qdd[j], m.rigid.qdd[j], b.rigid.qdd[j]];
            e = e.max(defect(q, qd)).max(RATE_WEIGHT * defect(qd, qdd));
        }
        if let (Some(ta), Some(tm), Some(tb)) = (a.rigid.twist.first(), m.rigid.twist.first(), b.rigid.twist.first()) {
            let (aa, am, ab) = (&a.rigid.accel[0], &m.rigid.accel[0], &b.rigid.accel[0]);
            for k in 0..6 {
                e = e.max(RATE_WEIGHT * defect([ta[k], tm[k], tb[k]], [aa[k], am[k], ab[k]]));
            }
        }
        out.push(e);
        i += per;
    }
    out
}

/// New interval shares of a phase (as many as `shares`) that equidistribute the error density
/// of `errors` (one per interval of `shares`).
pub fn equidistribute(shares: &[f64], errors: &[f64], method: Collocation) -> Vec<f64> {
    let n = shares.len();
    if n < 2 || errors.len() != n {
        return shares.to_vec();
    }
    let p1 = f64::from(order(method) + 1);
    let raw: Vec<f64> = shares
        .iter()
        .zip(errors)
        .map(|(&s, &e)| e.max(0.0).powf(1.0 / p1) / s)
        .collect();
    let mean = raw.iter().zip(shares).map(|(r, s)| r * s).sum::<f64>();
    if !(mean.is_finite() && mean > 0.0) {
        return shares.to_vec();
    }
    let density: Vec<f64> = raw.iter().map(|r| r.max(DENSITY_FLOOR * mean)).collect();
    let total: f64 = density.iter().zip(shares).map(|(d, s)| d * s).sum();
    // Walk the cumulative ∫ρ and cut it into n equal parts (ρ is constant on each old interval).
    let mut cuts = Vec::with_capacity(n + 1);
    cuts.push(0.0);
    let (mut t, mut acc, mut j) = (0.0, 0.0, 0);
    for k in 1..n {
        let goal = total * k as f64 / n as f64;
        while j < n && acc + density[j] * shares[j] < goal {
            acc += density[j] * shares[j];
            t += shares[j];
            j += 1;
        }
        let within = if j < n { (goal - acc) / density[j] } else { 0.0 };
        cuts.push((t + within).min(1.0));
    }
    cuts.push(1.0);
    cuts.windows(2).map(|w| (w[1] - w[0]).max(1e-6)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_errors_keep_a_uniform_mesh_and_a_hot_spot_draws_the_intervals() {
        let s = uniform(8);
        let same = equidistribute(&s, &[1e-6; 8], Collocation::HermiteSimpson);
        for (a, b) in same.iter().zip(&s) {
            assert!((a - b).abs() < 1e-12, "{same:?}");
        }
        // A large defect on the first interval: it is split, the rest widen, shares sum to 1.
        let mut e = vec![1e-9; 8];
        e[0] = 1e-3;
        let hot = equidistribute(&s, &e, Collocation::HermiteSimpson);
        assert!((hot.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(hot[0] < s[0] / 2.0 && hot[1] < s[0], "{hot:?}");
        assert!(hot[7] > s[7], "{hot:?}");
        // The floor bounds the widest interval.
        let widest = hot.iter().fold(0.0f64, |h, &x| h.max(x));
        assert!(widest < (1.0 + DENSITY_FLOOR) / (DENSITY_FLOOR * 8.0), "{hot:?}");
        // Hermite–Simpson's knots halve each interval.
        assert_eq!(
            knot_shares(&[0.25, 0.75], Collocation::HermiteSimpson),
            vec![0.125, 0.125, 0.375, 0.375]
        );
    }
}
