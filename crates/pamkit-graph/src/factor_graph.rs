//! The factor graph: an ordered list of factors over the variables of a [`Values`], and its
//! total error `½ Σ ‖r/σ‖²` (thesis §5.1.1: variables are nodes, factors are constraints).
//!
//! Factors are stored as `Box<dyn Linearize>`. The one virtual call per factor and
//! linearization is negligible next to the dual-number residual behind it, which is
//! monomorphized per factor type; trait objects let any module (the jump planner, say) add
//! its own factor types without a central enum, and mix automatic and analytic Jacobians.

use std::collections::HashSet;

use super::error::GraphError;
use super::factor::Linearize;
use super::variables::Values;

/// An ordered collection of factors. Factor order fixes the summation order of errors and of
/// the normal equations, so results do not depend on thread count.
#[derive(Default)]
pub struct Graph {
    factors: Vec<Box<dyn Linearize>>,
}

impl std::fmt::Debug for Graph {
    /// Factor count and kinds, in order.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Graph")
            .field("factors", &self.factors.iter().map(|x| x.kind()).collect::<Vec<_>>())
            .finish()
    }
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty graph with room for `n` factors.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            factors: Vec::with_capacity(n),
        }
    }

    /// Add a factor; returns its index.
    pub fn add<L: Linearize + 'static>(&mut self, factor: L) -> usize {
        self.add_boxed(Box::new(factor))
    }

    /// Add an already boxed factor; returns its index.
    pub fn add_boxed(&mut self, factor: Box<dyn Linearize>) -> usize {
        self.factors.push(factor);
        self.factors.len() - 1
    }

    /// Number of factors.
    pub fn len(&self) -> usize {
        self.factors.len()
    }

    /// Whether the graph has no factors.
    pub fn is_empty(&self) -> bool {
        self.factors.is_empty()
    }

    /// Factor `i`, if any.
    pub fn factor(&self, i: usize) -> Option<&dyn Linearize> {
        self.factors.get(i).map(|f| f.as_ref())
    }

    /// All factors in order.
    pub fn factors(&self) -> &[Box<dyn Linearize>] {
        &self.factors
    }

    /// Check every factor against `values`: keys exist with the right kind, no key repeats
    /// within a factor, and the noise model has the residual's dimension.
    pub fn validate(&self, values: &Values) -> Result<(), GraphError> {
        let mut seen = HashSet::new();
        for f in &self.factors {
            seen.clear();
            for &key in f.keys() {
                values.get(key)?;
                if !seen.insert(key) {
                    return Err(GraphError::DuplicateKey { factor: f.kind(), key });
                }
            }
            if f.noise().dim() != f.residual_dim() {
                return Err(GraphError::DimensionMismatch {
                    what: format!("noise model of factor `{}`", f.kind()),
                    expected: f.residual_dim(),
                    found: f.noise().dim(),
                });
            }
        }
        Ok(())
    }

    /// Total error `½ Σ ‖r/σ‖²` at `values`, summed in factor order.
    pub fn error(&self, values: &Values) -> Result<f64, GraphError> {
        let mut r = Vec::new();
        let mut total = 0.0;
        for f in &self.factors {
            r.resize(f.residual_dim(), 0.0);
            f.evaluate(values, &mut r)?;
            total += f.noise().error(&r);
        }
        Ok(total)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Noise;
    use crate::factors::{BetweenScalar, PriorScalar};

    /// Graph error is ½Σ‖r/σ‖².
    #[test]
    fn error_is_half_the_whitened_sum_of_squares() {
        let mut v = Values::new();
        let a = v.add_scalar(1.0);
        let b = v.add_scalar(4.0);
        let mut g = Graph::new();
        g.add(PriorScalar::new(a, 0.0, Noise::isotropic(1, 0.5).unwrap()).unwrap());
        g.add(BetweenScalar::new(a, b, 2.0, Noise::unit(1)).unwrap());
        // ½((1/0.5)² + (3 − 2)²) = ½(4 + 1)
        assert!((g.error(&v).unwrap() - 2.5).abs() < 1e-15);
        g.validate(&v).unwrap();
        assert_eq!(g.len(), 2);
    }

    /// Validation reports duplicate and unknown keys by name.
    #[test]
    fn validation_names_the_bad_key() {
        let mut v = Values::new();
        let a = v.add_scalar(1.0);
        let mut g = Graph::new();
        g.add(BetweenScalar::new(a, a, 0.0, Noise::unit(1)).unwrap());
        let err = g.validate(&v).unwrap_err();
        assert!(
            matches!(
                err,
                GraphError::DuplicateKey {
                    factor: "between_scalar",
                    ..
                }
            ),
            "{err}"
        );

        let mut other = Values::new();
        other.add_scalar(0.0);
        let far = other.add_scalar(0.0);
        let mut g = Graph::new();
        g.add(PriorScalar::new(far, 0.0, Noise::unit(1)).unwrap());
        let err = g.validate(&v).unwrap_err();
        assert!(err.to_string().contains("s1"), "{err}");
        assert!(g.error(&v).is_err());
    }
}
