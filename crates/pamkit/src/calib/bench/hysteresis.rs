//! Rate-independent memory of the optical pressure sensor's viscoelastic diaphragm (thesis
//! §3.1.3, §3.3.2): a play (backlash) operator for its hysteresis loop and the first-cycle
//! offset after a long rest. Virtual bench (chosen models).

/// Play operator of width `width`: the output follows the input only once the input has
/// moved `width/2` past it, y ← min(x + w/2, max(x − w/2, y)). Rate-independent: the output
/// depends on the sequence of input values, not on their timing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Play {
    /// Loop width, in the input's unit.
    pub width: f64,
    output: f64,
}

impl Play {
    /// Virtual bench: a play operator at rest with output `initial`.
    pub fn new(width: f64, initial: f64) -> Self {
        Self {
            width: width.max(0.0),
            output: initial,
        }
    }

    /// Virtual bench: feed one input value; returns the new output.
    pub fn update(&mut self, x: f64) -> f64 {
        let h = 0.5 * self.width;
        self.output = self.output.max(x - h).min(x + h);
        self.output
    }

    /// The current output.
    pub fn output(&self) -> f64 {
        self.output
    }
}

/// First-cycle memory: after a long rest the diaphragm reads an extra offset that fades as
/// the pressure first climbs to full, fraction 1 − min(1, p_max / p_full) where p_max is the
/// highest pressure since the rest (thesis §3.1.3: the first of 10 cycles reads slightly
/// higher during inflation, later cycles agree).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstCycle {
    /// Pressure at which the offset has faded completely, Pa.
    pub p_full: f64,
    max_since_rest: f64,
}

impl FirstCycle {
    /// Virtual bench: a rested diaphragm (full offset).
    pub fn rested(p_full: f64) -> Self {
        Self {
            p_full,
            max_since_rest: 0.0,
        }
    }

    /// Virtual bench: feed one pressure (Pa); returns the fraction of the offset remaining.
    pub fn update(&mut self, p: f64) -> f64 {
        self.max_since_rest = self.max_since_rest.max(p);
        if self.p_full > 0.0 {
            1.0 - (self.max_since_rest / self.p_full).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle(n: usize, top: f64) -> Vec<f64> {
        (0..=2 * n)
            .map(|i| top * (1.0 - (i as f64 - n as f64).abs() / n as f64))
            .collect()
    }

    #[test]
    fn a_closed_loop_returns_to_the_same_output() {
        let mut play = Play::new(3.0, 0.0);
        let first: Vec<f64> = triangle(100, 55.0).iter().map(|&x| play.update(x)).collect();
        let second: Vec<f64> = triangle(100, 55.0).iter().map(|&x| play.update(x)).collect();
        // After the first loop has wiped out the initial state, each loop repeats exactly.
        let third: Vec<f64> = triangle(100, 55.0).iter().map(|&x| play.update(x)).collect();
        assert_eq!(second, third);
        assert_eq!(second.last(), third.last());
        assert_eq!(*second.last().unwrap(), 1.5);
        // Rising branch lags by w/2 below, falling branch by w/2 above: a loop of width w.
        assert!((second[60] - (33.0 - 1.5)).abs() < 1e-12);
        assert!((second[140] - (33.0 + 1.5)).abs() < 1e-12);
        assert_eq!(first[60], second[60]);
    }

    #[test]
    fn output_is_rate_independent() {
        // The same path sampled coarsely and finely (with repeats) ends in the same state at
        // every shared point.
        let coarse = [0.0, 10.0, 40.0, 20.0, 30.0, 5.0, 50.0];
        let mut fine_path = Vec::new();
        for w in coarse.windows(2) {
            for k in 0..37 {
                fine_path.push(w[0] + (w[1] - w[0]) * k as f64 / 37.0);
            }
        }
        fine_path.push(*coarse.last().unwrap());
        let (mut a, mut b) = (Play::new(4.0, 0.0), Play::new(4.0, 0.0));
        let coarse_out: Vec<f64> = coarse.iter().map(|&x| a.update(x)).collect();
        let fine_out: Vec<f64> = fine_path.iter().map(|&x| b.update(x)).collect();
        for (i, &c) in coarse_out.iter().enumerate() {
            assert!(
                (fine_out[i * 37] - c).abs() < 1e-12,
                "point {i}: {} vs {c}",
                fine_out[i * 37]
            );
        }
        let mut slow = Play::new(4.0, 0.0);
        for &x in &coarse {
            for _ in 0..5 {
                slow.update(x);
            }
        }
        assert_eq!(slow.output(), a.output());
    }

    #[test]
    fn first_cycle_offset_fades_once() {
        let mut m = FirstCycle::rested(55.0);
        assert_eq!(m.update(0.0), 1.0);
        assert!((m.update(27.5) - 0.5).abs() < 1e-15);
        assert_eq!(m.update(10.0), 0.5);
        assert_eq!(m.update(55.0), 0.0);
        assert_eq!(m.update(0.0), 0.0);
    }
}
