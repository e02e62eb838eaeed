//! Polynomials in one and two variables as calibration models produce them: a volume curve
//! V(c) (thesis Eq. 4.15), sensor curves (Fig. 2.7) and surfaces F(c, p) or c(V_L, V_P)
//! (Eq. 4.17, §3.1.4). Coefficients are plain monomials in SI units.

/// `Σ aₖ xᵏ`, coefficients lowest power first, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Polynomial1 {
    /// aₖ for k = 0, 1, …
    pub coefficients: Vec<f64>,
}

impl Polynomial1 {
    /// Value at `x` (Horner).
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        self.coefficients.iter().rev().fold(0.0, |acc, a| acc * x + a)
    }

    /// Value and derivative at `x`.
    #[inline]
    pub fn eval_with_derivative(&self, x: f64) -> (f64, f64) {
        let (mut v, mut d) = (0.0, 0.0);
        for &a in self.coefficients.iter().rev() {
            d = d * x + v;
            v = v * x + a;
        }
        (v, d)
    }

    /// The degree (index of the last coefficient).
    pub fn degree(&self) -> usize {
        self.coefficients.len().saturating_sub(1)
    }
}

/// Which monomials xⁱyʲ a surface uses, as (i, j) pairs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Terms(pub Vec<(u32, u32)>);

/// Highest power accepted in a term.
pub const MAX_POWER: u32 = 9;

impl Terms {
    /// Degree `dx` in x and `dy` in y, total degree at most max(dx, dy): the "polyXY"
    /// surfaces of MATLAB's curve fitting, which the thesis' "degree three in both
    /// dimensions" (§3.1.4) denotes — 10 terms for (3, 3).
    pub fn per_dimension(dx: u32, dy: u32) -> Self {
        let top = dx.max(dy);
        let mut t = Vec::new();
        for total in 0..=top {
            for i in (0..=total.min(dx)).rev() {
                let j = total - i;
                if j <= dy {
                    t.push((i, j));
                }
            }
        }
        Terms(t)
    }

    /// Every xⁱyʲ with i ≤ dx and j ≤ dy ((dx+1)(dy+1) terms).
    pub fn tensor(dx: u32, dy: u32) -> Self {
        Terms((0..=dx).flat_map(|i| (0..=dy).map(move |j| (i, j))).collect())
    }

    /// Thesis Eq. 4.17 with x = contraction, y = pressure: 1, c, p, c², cp, c³, c²p.
    pub fn eq_4_17() -> Self {
        Terms(vec![(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (3, 0), (2, 1)])
    }

    /// Parse "eq4.17", "cubic" (= per-dimension 3, 3), "I,J" (per-dimension), "tensor I,J",
    /// or a term list "00 10 01 20 11" (digit pairs: power of x then of y).
    pub fn parse(s: &str) -> Result<Self, String> {
        let s = s.trim();
        let pair = |t: &str| -> Option<(u32, u32)> {
            let (a, b) = t.split_once(',')?;
            Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
        };
        // Degrees are checked before the term set is built: "4000000000,4000000000" would
        // otherwise allocate billions of terms before the power check below.
        let degrees = |(i, j): (u32, u32)| -> Result<(u32, u32), String> {
            if i > MAX_POWER || j > MAX_POWER {
                return Err(format!(
                    "\"{s}\": degrees {i},{j}: powers above {MAX_POWER} are not supported"
                ));
            }
            Ok((i, j))
        };
        let terms = match s {
            "eq4.17" | "eq_4_17" | "4.17" => Self::eq_4_17(),
            "cubic" => Self::per_dimension(3, 3),
            _ if s.starts_with("tensor") => {
                let (i, j) = pair(s["tensor".len()..].trim())
                    .ok_or_else(|| format!("\"{s}\": expected \"tensor I,J\", e.g. \"tensor 3,1\""))
                    .and_then(degrees)?;
                Self::tensor(i, j)
            }
            _ if s.contains(',') => {
                let (i, j) = pair(s)
                    .ok_or_else(|| format!("\"{s}\": expected degrees \"I,J\", e.g. \"3,3\""))
                    .and_then(degrees)?;
                Self::per_dimension(i, j)
            }
            _ => {
                let mut t = Vec::new();
                for tok in s.split_whitespace() {
                    let d: Vec<u32> = tok.chars().filter_map(|c| c.to_digit(10)).collect();
                    if d.len() != 2 || tok.chars().count() != 2 {
                        return Err(format!(
                            "term \"{tok}\" in \"{s}\": expected two digits (power of the first input, then of the second), e.g. \"21\" for x²y"
                        ));
                    }
                    if t.contains(&(d[0], d[1])) {
                        return Err(format!("term \"{tok}\" appears twice in \"{s}\""));
                    }
                    t.push((d[0], d[1]));
                }
                if t.is_empty() {
                    return Err(
                        "empty term set: expected eq4.17, cubic, \"I,J\", \"tensor I,J\" or digit pairs such as \"00 10 01\""
                            .into(),
                    );
                }
                Terms(t)
            }
        };
        if let Some(&(i, j)) = terms.0.iter().find(|&&(i, j)| i > MAX_POWER || j > MAX_POWER) {
            return Err(format!("term x^{i}·y^{j}: powers above {MAX_POWER} are not supported"));
        }
        Ok(terms)
    }

    /// Whether every term's lower powers are also terms (then an affine change of variables
    /// maps the set onto itself, which the stable fit relies on).
    pub fn is_downward_closed(&self) -> bool {
        self.0
            .iter()
            .all(|&(i, j)| (i == 0 || self.0.contains(&(i - 1, j))) && (j == 0 || self.0.contains(&(i, j - 1))))
    }
}

/// `Σ a·xⁱ·yʲ` over (i, j, a) terms, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Polynomial2 {
    /// (power of x, power of y, coefficient).
    pub terms: Vec<(u32, u32, f64)>,
}

impl Polynomial2 {
    /// Value at (x, y).
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        self.terms
            .iter()
            .map(|&(i, j, a)| a * x.powi(i as i32) * y.powi(j as i32))
            .sum()
    }

    /// Value and partial derivatives (∂/∂x, ∂/∂y) at (x, y).
    #[inline]
    pub fn eval_with_gradient(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let (mut v, mut dx, mut dy) = (0.0, 0.0, 0.0);
        for &(i, j, a) in &self.terms {
            let (xi, yj) = (x.powi(i as i32), y.powi(j as i32));
            v += a * xi * yj;
            if i > 0 {
                dx += a * i as f64 * x.powi(i as i32 - 1) * yj;
            }
            if j > 0 {
                dy += a * j as f64 * xi * y.powi(j as i32 - 1);
            }
        }
        (v, dx, dy)
    }

    /// The coefficient of xⁱyʲ (0 if the term is absent).
    pub fn coefficient(&self, i: u32, j: u32) -> f64 {
        self.terms.iter().filter(|t| t.0 == i && t.1 == j).map(|t| t.2).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn term_sets_have_the_documented_sizes() {
        assert_eq!(Terms::per_dimension(3, 3).0.len(), 10);
        assert_eq!(Terms::per_dimension(3, 1).0.len(), 7);
        assert_eq!(Terms::tensor(3, 3).0.len(), 16);
        assert_eq!(Terms::eq_4_17().0.len(), 7);
        for t in [
            Terms::per_dimension(3, 3),
            Terms::per_dimension(2, 4),
            Terms::tensor(2, 3),
            Terms::eq_4_17(),
        ] {
            assert!(t.is_downward_closed(), "{t:?}");
        }
        assert!(!Terms(vec![(0, 0), (2, 0)]).is_downward_closed());
        // poly31: c³ but no c³p, and at most one power of p.
        let p31 = Terms::per_dimension(3, 1);
        assert!(p31.0.contains(&(2, 1)) && !p31.0.contains(&(3, 1)) && !p31.0.contains(&(0, 2)));
    }

    #[test]
    fn parsing_term_sets() {
        assert_eq!(Terms::parse("eq4.17").unwrap(), Terms::eq_4_17());
        assert_eq!(Terms::parse("3, 2").unwrap(), Terms::per_dimension(3, 2));
        assert_eq!(
            Terms::parse("tensor 1,1").unwrap(),
            Terms(vec![(0, 0), (0, 1), (1, 0), (1, 1)])
        );
        assert_eq!(Terms::parse("00 10 21").unwrap(), Terms(vec![(0, 0), (1, 0), (2, 1)]));
        assert!(Terms::parse("00 1").unwrap_err().contains("\"1\""));
        assert!(Terms::parse("00 00").unwrap_err().contains("twice"));
        assert!(Terms::parse("").is_err());
        assert!(Terms::parse("12,1").unwrap_err().contains("above 9"));
        // Found by the fuzz tests: huge degrees are refused before the term set is built
        // (this used to allocate until the process ran out of memory).
        for huge in ["4000000000,4000000000", "tensor 100000,100000"] {
            let e = Terms::parse(huge).unwrap_err();
            assert!(e.contains(huge) && e.contains("above 9"), "{e}");
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        let p = Polynomial2 {
            terms: vec![(0, 0, 1.0), (1, 0, -2.0), (2, 1, 0.5), (0, 3, 0.25), (3, 2, -0.1)],
        };
        let (x, y, h) = (0.7, -1.3, 1e-6);
        let (_, dx, dy) = p.eval_with_gradient(x, y);
        assert_relative_eq!(
            dx,
            (p.eval(x + h, y) - p.eval(x - h, y)) / (2.0 * h),
            max_relative = 1e-8
        );
        assert_relative_eq!(
            dy,
            (p.eval(x, y + h) - p.eval(x, y - h)) / (2.0 * h),
            max_relative = 1e-8
        );
        let q = Polynomial1 {
            coefficients: vec![1.0, -3.0, 0.5, 2.0],
        };
        let (v, d) = q.eval_with_derivative(0.3);
        assert_relative_eq!(v, 1.0 - 0.9 + 0.045 + 0.054, epsilon = 1e-15);
        assert_relative_eq!(d, (q.eval(0.3 + h) - q.eval(0.3 - h)) / (2.0 * h), max_relative = 1e-8);
    }
}
