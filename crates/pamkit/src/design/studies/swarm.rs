//! One particle swarm over a design problem (thesis §6.2), with a per-iteration callback for
//! progress, checkpoints and stopping.

use crate::design::problem::{DesignProblem, Evaluation};
use crate::design::pso::{Bound, PsoError, PsoSettings, PsoState, pso_run};

/// What a swarm found.
#[derive(Debug, Clone, PartialEq)]
pub struct SwarmOutcome {
    /// Best design (SI values, one per variable).
    pub best: Vec<f64>,
    /// Its evaluation.
    pub eval: Evaluation,
    /// (iteration, best −cost so far: the best jump height, by default).
    pub history: Vec<(f64, f64)>,
    /// Simulations run.
    pub evaluations: usize,
    /// Stopped by the callback before the last iteration.
    pub stopped_early: bool,
}

/// Run the swarm of `settings` on `problem` (from `start` when resuming); `on_iteration` runs
/// after every iteration and returns false to stop early. The best design is re-evaluated.
pub fn run_swarm(
    problem: &DesignProblem,
    settings: &PsoSettings,
    start: Option<PsoState>,
    mut on_iteration: impl FnMut(&PsoState) -> bool,
) -> Result<SwarmOutcome, PsoError> {
    let bounds: Vec<Bound> = problem.variables.iter().map(|v| v.bound).collect();
    let mut history = Vec::new();
    let state = pso_run(
        settings,
        &bounds,
        start,
        &|| problem.scratch(),
        &|s, x| problem.evaluate(s, x).cost,
        |st| {
            history.push((st.iteration as f64, -st.global_best_value));
            on_iteration(st)
        },
    )?;
    let best = state.best_design(&bounds);
    let eval = problem.evaluate(&mut problem.scratch(), &best);
    Ok(SwarmOutcome {
        best,
        eval,
        history,
        evaluations: state.evaluations,
        stopped_early: state.iteration < settings.iterations,
    })
}

/// The lowest-cost of (restart, outcome) runs (the lower restart on a tie), its `evaluations`
/// counting every restart's simulations; `None` without runs.
pub fn best_of_restarts(runs: Vec<(usize, SwarmOutcome)>) -> Option<SwarmOutcome> {
    // Saturating: the counts may come from part files (an overflow would panic in debug builds).
    let total = runs.iter().fold(0usize, |t, (_, o)| t.saturating_add(o.evaluations));
    let (_, mut best) = runs
        .into_iter()
        .min_by(|x, y| x.1.eval.cost.total_cmp(&y.1.eval.cost).then(x.0.cmp(&y.0)))?;
    best.evaluations = total;
    Some(best)
}
