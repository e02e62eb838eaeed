//! Sharded runs: `--shard i/n` splits a sweep's evaluations or a swarm's restarts across
//! processes; each writes a part file (JSON), and merging the parts gives exactly the
//! unsharded result. Merging checks the parts belong together and cover everything once.

use super::format_error::{FormatError, read_text};
use super::swarm::{SwarmOutcome, best_of_restarts};
use super::{CamStudy, CombinedStudy};
use crate::design::problem::Evaluation;
use crate::design::sweep::{SweepError, shard_range};
use crate::design::thesis_setup::StudySetup;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Shard `index` of `count` (0-based), written `i/n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based shard index, below `count`.
    pub index: usize,
    /// Number of shards, ≥ 1.
    pub count: usize,
}

impl Shard {
    /// Parse `i/n` (e.g. `0/4`), checking the shard exists.
    pub fn parse(spec: &str) -> Result<Self, String> {
        let parsed = spec
            .split_once('/')
            .and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
        let (index, count): (usize, usize) = parsed.ok_or_else(|| format!("{spec:?} should be i/n, e.g. 0/4"))?;
        if count == 0 {
            return Err(format!("{spec:?}: the number of shards n must be at least 1"));
        }
        if index >= count {
            return Err(format!(
                "shard {index} does not exist among {count} (shards are numbered 0 to {})",
                count.saturating_sub(1)
            ));
        }
        Ok(Self { index, count })
    }

    /// This shard's contiguous range of `len` items.
    pub fn range(&self, len: usize) -> Result<Range<usize>, SweepError> {
        shard_range(len, self.index, self.count)
    }

    /// `pulley.part-0-of-3.json`-style suffix: `{kind}-{i}-of-{n}.json`.
    pub fn file_name(&self, study: &str, kind: &str) -> String {
        format!("{study}.{kind}-{}-of-{}.json", self.index, self.count)
    }
}

/// One evaluation as a JSON row: cost, feasible, lifted off, then the five measures (null when
/// not finite).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct EvaluationRow(
    f64,
    bool,
    bool,
    Option<f64>,
    Option<f64>,
    Option<f64>,
    Option<f64>,
    Option<f64>,
);

impl From<&Evaluation> for EvaluationRow {
    fn from(e: &Evaluation) -> Self {
        let f = |x: f64| x.is_finite().then_some(x);
        Self(
            e.cost,
            e.feasible,
            e.lifted_off,
            f(e.jump_height),
            f(e.com_rise),
            f(e.liftoff_time),
            f(e.air_used),
            f(e.peak_pressure_gauge),
        )
    }
}

impl From<EvaluationRow> for Evaluation {
    fn from(r: EvaluationRow) -> Self {
        let f = |x: Option<f64>| x.unwrap_or(f64::NAN);
        Self {
            cost: r.0,
            feasible: r.1,
            lifted_off: r.2,
            jump_height: f(r.3),
            com_rise: f(r.4),
            liftoff_time: f(r.5),
            air_used: f(r.6),
            peak_pressure_gauge: f(r.7),
        }
    }
}

/// A sweep's part file: the evaluations of one shard's contiguous range.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepPart {
    /// The sweep study (stiffness, timing or pulley).
    pub study: String,
    /// Grid points per axis.
    pub points: usize,
    /// `[i, n]`.
    pub shard: [usize; 2],
    /// `[start, end)` of the evaluations, in the study's job order.
    pub range: [usize; 2],
    /// The study's number of evaluations.
    pub total: usize,
    evaluations: Vec<EvaluationRow>,
}

impl SweepPart {
    /// The part of `shard` over `range` of a `total`-job sweep, holding `evaluations`.
    pub fn new(
        study: &str,
        points: usize,
        shard: Shard,
        range: Range<usize>,
        total: usize,
        evaluations: &[Evaluation],
    ) -> Self {
        Self {
            study: study.to_string(),
            points,
            shard: [shard.index, shard.count],
            range: [range.start, range.end],
            total,
            evaluations: evaluations.iter().map(EvaluationRow::from).collect(),
        }
    }
}

/// One restart of a swarm in a part file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RestartRun {
    /// Restart number (its seed is the study's seed plus this).
    pub restart: usize,
    /// Best design, SI.
    pub best: Vec<f64>,
    /// Its cost.
    pub cost: f64,
    /// (iteration, best −cost so far).
    pub history: Vec<(f64, f64)>,
    /// Simulations run.
    pub evaluations: usize,
    /// Stopped before its last iteration.
    pub stopped_early: bool,
}

/// A swarm's part file: some of its independent restarts.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SwarmPart {
    /// The swarm study (cam or combined).
    pub study: String,
    /// Always `swarm` (sweep parts have no kind).
    pub kind: String,
    /// Particles per iteration.
    pub particles: usize,
    /// Iterations.
    pub iterations: usize,
    /// Seed of restart 0.
    pub seed: u64,
    /// The study's number of restarts.
    pub restarts: usize,
    /// `[i, n]`.
    pub shard: [usize; 2],
    /// `[start, end)` of the restarts.
    pub range: [usize; 2],
    /// The restarts this shard ran.
    pub runs: Vec<RestartRun>,
}

impl SwarmPart {
    /// The part of `shard` over the restarts `range`, from (restart, outcome) `runs`.
    pub fn new(
        study: &str,
        settings: (usize, usize, u64),
        restarts: usize,
        shard: Shard,
        range: Range<usize>,
        runs: &[(usize, SwarmOutcome)],
    ) -> Self {
        let (particles, iterations, seed) = settings;
        Self {
            study: study.to_string(),
            kind: "swarm".into(),
            particles,
            iterations,
            seed,
            restarts,
            shard: [shard.index, shard.count],
            range: [range.start, range.end],
            runs: runs
                .iter()
                .map(|(r, o)| RestartRun {
                    restart: *r,
                    best: o.best.clone(),
                    cost: o.eval.cost,
                    history: o.history.clone(),
                    evaluations: o.evaluations,
                    stopped_early: o.stopped_early,
                })
                .collect(),
        }
    }
}

/// A part file of either kind.
#[derive(Debug, Clone)]
pub enum PartFile {
    /// Of a sharded sweep.
    Sweep(SweepPart),
    /// Of sharded swarm restarts.
    Swarm(SwarmPart),
}

impl PartFile {
    /// The part as JSON text.
    pub fn to_json(&self) -> String {
        let text = match self {
            PartFile::Sweep(p) => serde_json::to_string_pretty(p),
            PartFile::Swarm(p) => serde_json::to_string_pretty(p),
        };
        text.unwrap_or_default()
    }

    /// Parse a part file's text.
    pub fn parse(text: &str, source_name: &str) -> Result<Self, FormatError> {
        let bad = |e: serde_json::Error| FormatError::new(source_name, "json", format!("not a part file: {e}"));
        let v: serde_json::Value = serde_json::from_str(text).map_err(bad)?;
        if v["kind"] == "swarm" {
            serde_json::from_value(v).map(PartFile::Swarm).map_err(bad)
        } else {
            let part: SweepPart = serde_json::from_value(v).map_err(bad)?;
            if part.study.is_empty() || part.points < 2 || part.total == 0 {
                return Err(FormatError::new(
                    source_name,
                    "study",
                    format!(
                        "study {:?} with {} points and {} evaluations: expected a study name, at least 2 points and at least 1 evaluation",
                        part.study, part.points, part.total
                    ),
                ));
            }
            Ok(PartFile::Sweep(part))
        }
    }

    /// Read a part file (errors name the path).
    pub fn read(path: &std::path::Path) -> Result<Self, FormatError> {
        Self::parse(&read_text(path)?, &path.display().to_string())
    }
}

/// A sweep put back together from its parts.
#[derive(Debug, Clone, PartialEq)]
pub struct MergedSweep {
    /// The study.
    pub study: String,
    /// Grid points per axis.
    pub points: usize,
    /// Every evaluation, in job order.
    pub evaluations: Vec<Evaluation>,
}

/// A swarm study put back together from its parts: the best restart.
#[derive(Debug, Clone, PartialEq)]
pub struct MergedSwarm {
    /// The study (cam or combined).
    pub study: String,
    /// Particles per iteration.
    pub particles: usize,
    /// Iterations.
    pub iterations: usize,
    /// Seed of restart 0.
    pub seed: u64,
    /// Restarts merged.
    pub restarts: usize,
    /// The best restart (its evaluation re-scored by [`MergedSwarm::rescore`]), counting every
    /// restart's simulations.
    pub best: SwarmOutcome,
}

/// Merged part files.
#[derive(Debug, Clone, PartialEq)]
pub enum Merged {
    /// A sweep.
    Sweep(MergedSweep),
    /// Swarm restarts.
    Swarm(MergedSwarm),
}

/// Merge named part files (all of one study): every item exactly once.
pub fn merge_parts(parts: Vec<(String, PartFile)>) -> Result<Merged, FormatError> {
    let mut sweeps = Vec::new();
    let mut swarms = Vec::new();
    for (name, p) in parts {
        match p {
            PartFile::Sweep(s) => sweeps.push((name, s)),
            PartFile::Swarm(s) => swarms.push((name, s)),
        }
    }
    match (sweeps.is_empty(), swarms.is_empty()) {
        (false, true) => merge_sweep(sweeps).map(Merged::Sweep),
        (true, false) => merge_swarm(swarms).map(Merged::Swarm),
        (true, true) => Err(FormatError::new("merge", "parts", "no part files given")),
        (false, false) => Err(FormatError::new(
            &swarms[0].0,
            "kind",
            format!("a swarm part mixed with the sweep part {}", sweeps[0].0),
        )),
    }
}

fn merge_sweep(mut parts: Vec<(String, SweepPart)>) -> Result<MergedSweep, FormatError> {
    let (study, points, total) = (parts[0].1.study.clone(), parts[0].1.points, parts[0].1.total);
    if let Some((name, p)) = parts
        .iter()
        .find(|(_, p)| p.study != study || p.points != points || p.total != total)
    {
        return Err(FormatError::new(
            name,
            "study",
            format!(
                "study {:?} with {} points and {} evaluations, but {} is study {study:?} with {points} points and {total} evaluations: parts of different runs",
                p.study, p.points, p.total, parts[0].0
            ),
        ));
    }
    parts.sort_by_key(|(_, p)| p.range[0]);
    // Not `with_capacity(total)`: `total` is read from the file (u64::MAX would abort).
    let mut all = Vec::new();
    for (name, p) in parts {
        if p.range[0] != all.len() {
            return Err(FormatError::new(
                &name,
                "range",
                format!(
                    "starts at evaluation {} but the parts before end at {} — a shard is missing or repeated",
                    p.range[0],
                    all.len()
                ),
            ));
        }
        if p.evaluations.len() != p.range[1].saturating_sub(p.range[0]) {
            return Err(FormatError::new(
                &name,
                "evaluations",
                format!("{} evaluations for the range {:?}", p.evaluations.len(), p.range),
            ));
        }
        all.extend(p.evaluations.into_iter().map(Evaluation::from));
    }
    if all.len() != total {
        return Err(FormatError::new(
            &study,
            "parts",
            format!(
                "the parts cover {} of {total} evaluations — a shard is missing",
                all.len()
            ),
        ));
    }
    Ok(MergedSweep {
        study,
        points,
        evaluations: all,
    })
}

fn merge_swarm(parts: Vec<(String, SwarmPart)>) -> Result<MergedSwarm, FormatError> {
    let h = &parts[0].1;
    let key = (h.study.clone(), h.particles, h.iterations, h.seed, h.restarts);
    let mut runs: Vec<(usize, SwarmOutcome)> = Vec::new();
    for (name, p) in &parts {
        if (p.study.clone(), p.particles, p.iterations, p.seed, p.restarts) != key {
            return Err(FormatError::new(
                name,
                "study",
                format!("not a part of the same {} swarm", key.0),
            ));
        }
        for r in &p.runs {
            if runs.iter().any(|(x, _)| *x == r.restart) {
                return Err(FormatError::new(
                    name,
                    "runs",
                    format!("restart {} appears twice", r.restart),
                ));
            }
            let eval = Evaluation {
                cost: r.cost,
                ..Evaluation::unscored()
            };
            let outcome = SwarmOutcome {
                best: r.best.clone(),
                eval,
                history: r.history.clone(),
                evaluations: r.evaluations,
                stopped_early: r.stopped_early,
            };
            runs.push((r.restart, outcome));
        }
    }
    let (study, particles, iterations, seed, restarts) = key;
    if runs.len() != restarts {
        return Err(FormatError::new(
            &study,
            "parts",
            format!(
                "the parts hold {} of {restarts} restarts — a shard is missing",
                runs.len()
            ),
        ));
    }
    let best = best_of_restarts(runs).ok_or_else(|| FormatError::new(&study, "runs", "no restart ran"))?;
    Ok(MergedSwarm {
        study,
        particles,
        iterations,
        seed,
        restarts,
        best,
    })
}

impl MergedSwarm {
    /// Re-evaluate the best design on its study's problem (part files keep only its cost).
    pub fn rescore(&mut self, setup: &StudySetup) -> Result<(), FormatError> {
        let err = |m: String| FormatError::new(&self.study, "study", m);
        let problem = match self.study.as_str() {
            "cam" => CamStudy::problem(setup),
            "combined" => CombinedStudy::problem(setup),
            other => return Err(err(format!("{other:?}: expected cam or combined"))),
        }
        .map_err(|e| err(e.to_string()))?;
        if self.best.best.len() != problem.variables.len() {
            return Err(err(format!(
                "the best design of the parts has {} values but the study has {} variables",
                self.best.best.len(),
                problem.variables.len()
            )));
        }
        self.best.eval = problem.evaluate(&mut problem.scratch(), &self.best.best);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(h: f64) -> Evaluation {
        Evaluation {
            cost: -h,
            feasible: true,
            lifted_off: true,
            jump_height: h,
            com_rise: h * 0.9,
            liftoff_time: f64::NAN,
            air_used: 1e-4,
            peak_pressure_gauge: 4e5,
        }
    }

    fn sweep_parts(total: usize, n: usize) -> Vec<(String, PartFile)> {
        let all: Vec<Evaluation> = (0..total).map(|i| eval(i as f64 * 0.01)).collect();
        (0..n)
            .map(|i| {
                let shard = Shard { index: i, count: n };
                let r = shard.range(total).unwrap();
                let part = PartFile::Sweep(SweepPart::new("pulley", 7, shard, r.clone(), total, &all[r]));
                let text = part.to_json();
                (format!("p{i}"), PartFile::parse(&text, "p").unwrap())
            })
            .collect()
    }

    fn same(a: &Evaluation, b: &Evaluation) -> bool {
        let eq = |x: f64, y: f64| x == y || (x.is_nan() && y.is_nan());
        eq(a.cost, b.cost) && eq(a.jump_height, b.jump_height) && eq(a.liftoff_time, b.liftoff_time)
    }

    #[test]
    fn shards_parse_and_name_their_files() {
        assert_eq!(Shard::parse(" 1 / 4").unwrap(), Shard { index: 1, count: 4 });
        assert!(Shard::parse("3/3").unwrap_err().contains("shard 3"));
        assert!(Shard::parse("two").unwrap_err().contains("i/n"));
        assert!(Shard::parse("0/0").unwrap_err().contains("at least 1"));
        assert_eq!(
            Shard { index: 0, count: 3 }.file_name("pulley", "part"),
            "pulley.part-0-of-3.json"
        );
    }

    #[test]
    fn sweep_parts_merge_in_any_order_into_the_whole() {
        let mut parts = sweep_parts(10, 3);
        parts.reverse();
        let Merged::Sweep(m) = merge_parts(parts).unwrap() else {
            panic!("a sweep")
        };
        assert_eq!((m.study.as_str(), m.points, m.evaluations.len()), ("pulley", 7, 10));
        for (i, e) in m.evaluations.iter().enumerate() {
            assert!(
                same(e, &eval(i as f64 * 0.01)),
                "evaluation {i} survives the round trip"
            );
        }
    }

    #[test]
    fn missing_repeated_or_foreign_parts_are_refused() {
        let parts = sweep_parts(10, 3);
        let missing = vec![parts[0].clone(), parts[2].clone()];
        assert!(merge_parts(missing).unwrap_err().message.contains("missing"));
        let repeated = vec![parts[0].clone(), parts[0].clone(), parts[1].clone(), parts[2].clone()];
        assert!(merge_parts(repeated).unwrap_err().message.contains("repeated"));
        let mut foreign = sweep_parts(10, 3);
        if let PartFile::Sweep(p) = &mut foreign[1].1 {
            p.study = "timing".into();
        }
        assert_eq!(merge_parts(foreign).unwrap_err().source_name, "p1");
        assert_eq!(PartFile::parse("[1, 2]", "x.json").unwrap_err().key, "json");
        // Found while writing the fuzz tests: a part claiming 2⁶⁴ − 1 evaluations is an error, not a
        // capacity-overflow panic.
        let mut huge = sweep_parts(5, 1).remove(0);
        if let PartFile::Sweep(p) = &mut huge.1 {
            p.total = usize::MAX;
        }
        let text = huge.1.to_json();
        let back = PartFile::parse(&text, "huge.json").unwrap();
        assert_eq!(merge_parts(vec![("huge.json".into(), back)]).unwrap_err().key, "parts");
    }

    fn outcome(cost: f64, evaluations: usize) -> SwarmOutcome {
        SwarmOutcome {
            best: vec![cost; 4],
            eval: eval(-cost),
            history: vec![(0.0, -cost)],
            evaluations,
            stopped_early: false,
        }
    }

    #[test]
    fn swarm_parts_merge_to_the_best_restart_counting_every_simulation() {
        let runs = [(0, outcome(-0.2, 10)), (1, outcome(-0.3, 11)), (2, outcome(-0.25, 12))];
        let parts: Vec<(String, PartFile)> = [(0, 0..2), (1, 2..3)]
            .into_iter()
            .map(|(i, r)| {
                let shard = Shard { index: i, count: 2 };
                let p = SwarmPart::new("cam", (6, 2, 1), 3, shard, r.clone(), &runs[r]);
                (
                    format!("s{i}"),
                    PartFile::parse(&PartFile::Swarm(p).to_json(), "s").unwrap(),
                )
            })
            .collect();
        let Merged::Swarm(m) = merge_parts(parts.clone()).unwrap() else {
            panic!("a swarm")
        };
        assert_eq!((m.best.eval.cost, m.best.evaluations, m.restarts), (-0.3, 33, 3));
        assert_eq!(m.best.best, vec![-0.3; 4]);
        let short = vec![parts[0].clone()];
        assert!(merge_parts(short).unwrap_err().message.contains("2 of 3 restarts"));
        let twice = vec![parts[0].clone(), parts[0].clone(), parts[1].clone()];
        assert!(merge_parts(twice).unwrap_err().message.contains("appears twice"));
        let mixed = vec![parts[0].clone(), sweep_parts(4, 1).remove(0)];
        assert_eq!(merge_parts(mixed).unwrap_err().key, "kind");
    }
}
