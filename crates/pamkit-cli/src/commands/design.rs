//! `pamkit design <study>`: the thesis' design studies of the jumping robot (ch. 6) —
//! tendon stiffness, activation timing, pulley radius and linear cams — each writing a
//! CSV of every evaluation, an SVG plot and a summary that sets the thesis' finding beside ours.

use crate::output::{write_atomic, write_json};
use anyhow::{Result, anyhow};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::design::studies::muscle_length::MUSCLE_LENGTH_SCALES;
use pamkit::design::studies::{
    self, CamStudy, CombinedStudy, Finding, MuscleLengthStudy, PulleyStudy, StiffnessStudy, SwarmOutcome, SweepJobs,
    TimingStudy, knee_exo_findings, run_swarm,
};
use pamkit::design::{
    Bound, Constraints, DesignProblem, DesignVariable, Evaluation, JointGroup, Objective, Parameter, PsoSettings,
    PsoState, StudySetup, shard_range,
};
use pamkit::model::Robot;
use pamkit_report::{ContourPlot, LegendPos, LinePlot, Marker, Scale, Series};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The design studies.
#[derive(Subcommand)]
pub enum DesignCommand {
    /// Hip × knee tendon stiffness, 10–10,000 N/cm on log axes (thesis §6.3.1, Fig. 6.7).
    Stiffness(StudyArgs),
    /// Jump height against hip activation offset, −100 to +100 ms (thesis Figs. 6.10, 6.14).
    Timing(StudyArgs),
    /// One pulley radius for every joint (thesis Fig. 6.15).
    Pulley(StudyArgs),
    /// Linear hip and knee cams by particle swarm (thesis §6.3.2, Table 6.1).
    Cam(PsoArgs),
    /// Longer muscles (1×–5×), best pulley against best cams at each length (thesis Figs. 6.18–6.21).
    MuscleLength(MuscleLengthArgs),
    /// Stiffness, cams and activation timing together by particle swarm (thesis §6.3.3).
    Combined(PsoArgs),
    /// The 1-DOF knee exoskeleton: assistance torque against flexion for a pulley and levers (thesis §6.1, Fig. 6.4).
    KneeExo(KneeExoArgs),
    /// A particle swarm over any variables, bounds and objective from a study file (TOML).
    Pso(PsoFileArgs),
    /// Combine the part files of sharded sweeps or swarm restarts (`--shard i/n`) into the study outputs.
    Merge(MergeArgs),
}

/// `pamkit design muscle-length`: one swarm per length, so smaller swarms by default.
#[derive(Args)]
pub struct MuscleLengthArgs {
    /// Particles per iteration of each length's cam swarm.
    #[arg(long, default_value_t = 1000)]
    pub particles: usize,
    /// Iterations of each length's cam swarm.
    #[arg(long, default_value_t = 20)]
    pub iterations: usize,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder (default `pamkit-out/design/muscle-length`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `pamkit design knee-exo`.
#[derive(Args)]
pub struct KneeExoArgs {
    /// Muscle pressure (gauge unless absolute); 150 kPa puts the thesis' 5 cm, 0° lever at 18 N·m.
    #[arg(long, default_value = "150 kPa")]
    pub pressure: String,
    /// Output folder (default `pamkit-out/design/knee-exo`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `pamkit design pso`.
#[derive(Args)]
pub struct PsoFileArgs {
    /// Study file (TOML): variables, objective, constraints and swarm settings.
    pub study: PathBuf,
    /// Output folder (default `pamkit-out/design/<study name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the swarm's state here after every iteration (JSON), to resume later.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Resume from a checkpoint written by `--checkpoint`.
    #[arg(long)]
    pub resume: Option<PathBuf>,
}

/// `pamkit design merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// Part files written by `--shard` (all shards of one study).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Output folder (default `pamkit-out/design/<study>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Where a sweep study's evaluations come from.
enum Source {
    /// Simulate every point here.
    Compute,
    /// Simulate shard i of n and write a part file.
    Shard(usize, usize),
    /// Evaluations merged from part files.
    Merged(Vec<Evaluation>),
}

/// Options shared by the sweep studies.
#[derive(Args, Clone)]
pub struct StudyArgs {
    /// Grid points per axis.
    #[arg(long, default_value_t = 21)]
    pub points: usize,
    /// Evaluate only shard `i` of `n` (`i/n`, 0-based) and write a part file for `pamkit design merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Output folder (default `pamkit-out/design/<study>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Options of the particle-swarm studies.
#[derive(Args)]
pub struct PsoArgs {
    /// Particles per iteration (thesis: 5000).
    #[arg(long, default_value_t = 5000)]
    pub particles: usize,
    /// Iterations (thesis: 50).
    #[arg(long, default_value_t = 50)]
    pub iterations: usize,
    /// Random seed (the same seed gives the same result on any number of threads).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder (default `pamkit-out/design/<study>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the swarm's state here after every iteration (JSON), to resume later.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Resume from a checkpoint written by `--checkpoint` (same study and settings).
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Independent swarms to run (seeds seed, seed+1, …); the best of them is the answer.
    #[arg(long, default_value_t = 1)]
    pub restarts: usize,
    /// Run only shard `i` of `n` of the restarts (`i/n`) and write a part file for `pamkit design merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// The outcome merged from part files (set by `design merge`).
    #[arg(skip)]
    pub merged: Option<SwarmOutcome>,
}

/// Set by Ctrl-C: swarms stop after the current iteration and report the best design so far.
static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Install the Ctrl-C handler once (a second Ctrl-C ends the program at once).
fn catch_ctrl_c() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if STOP.swap(true, std::sync::atomic::Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("\nstopping after this iteration (Ctrl-C again to quit now)…");
        });
    });
}

/// The swarm state as JSON (non-finite values as null).
fn state_json(study: &str, settings: &PsoSettings, st: &PsoState) -> Value {
    let num = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
    json!({
        "study": study, "particles": settings.particles, "iterations": settings.iterations, "seed": settings.seed,
        "iteration": st.iteration, "evaluations": st.evaluations,
        "positions": st.positions, "velocities": st.velocities, "best_positions": st.best_positions,
        "best_values": st.best_values.iter().map(|&v| num(v)).collect::<Vec<_>>(),
        "global_best": st.global_best, "global_best_value": num(st.global_best_value),
    })
}

/// Read a checkpoint back, checking it belongs to this study and these settings.
fn state_from_json(path: &Path, study: &str, settings: &PsoSettings) -> Result<PsoState> {
    let text = std::fs::read_to_string(path).map_err(|e| anyhow!("--resume: cannot read {}: {e}", path.display()))?;
    let v: Value =
        serde_json::from_str(&text).map_err(|e| anyhow!("--resume: {} is not a checkpoint: {e}", path.display()))?;
    let bad = |what: &str| anyhow!("--resume: {}: {what}", path.display());
    if v["study"] != study {
        return Err(bad(&format!("written by the {} study, not {study}", v["study"])));
    }
    for (key, want) in [("particles", settings.particles as u64), ("seed", settings.seed)] {
        if v[key].as_u64() != Some(want) {
            return Err(bad(&format!("{key} is {} but this run has {want}", v[key])));
        }
    }
    let mat = |key: &str| -> Result<Vec<Vec<f64>>> {
        serde_json::from_value(v[key].clone()).map_err(|_| bad(&format!("\"{key}\" is not a list of number lists")))
    };
    let vals = |x: &Value| x.as_f64().unwrap_or(f64::INFINITY);
    Ok(PsoState {
        iteration: v["iteration"].as_u64().ok_or_else(|| bad("no iteration"))? as usize,
        positions: mat("positions")?,
        velocities: mat("velocities")?,
        best_positions: mat("best_positions")?,
        best_values: v["best_values"]
            .as_array()
            .ok_or_else(|| bad("no best_values"))?
            .iter()
            .map(vals)
            .collect(),
        global_best: serde_json::from_value(v["global_best"].clone()).map_err(|_| bad("bad global_best"))?,
        global_best_value: vals(&v["global_best_value"]),
        evaluations: v["evaluations"].as_u64().unwrap_or(0) as usize,
    })
}

/// Run a design study.
pub fn run(cmd: &DesignCommand) -> Result<()> {
    let setup = StudySetup::thesis(&Robot::jumping_robot()?);
    match cmd {
        DesignCommand::Stiffness(a) => stiffness(&setup, a, source(a)?),
        DesignCommand::Timing(a) => timing(&setup, a, source(a)?),
        DesignCommand::Pulley(a) => pulley(&setup, a, source(a)?),
        DesignCommand::Merge(m) => merge(&setup, m),
        DesignCommand::Pso(a) => pso_file(&setup, a),
        DesignCommand::KneeExo(a) => knee_exo(a),
        DesignCommand::Cam(a) => cam(&setup, a),
        DesignCommand::MuscleLength(m) => muscle_length(&setup, m),
        DesignCommand::Combined(a) => combined(&setup, a),
    }
}

fn out_dir(given: &Option<PathBuf>, study: &str) -> Result<PathBuf> {
    let d = given
        .clone()
        .unwrap_or_else(|| PathBuf::from("pamkit-out/design").join(study));
    std::fs::create_dir_all(&d).map_err(|e| anyhow!("cannot create {}: {e}", d.display()))?;
    Ok(d)
}

fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} jumps, {per_sec}, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// Evaluate (problem index, design) jobs with the library's parallel batches, ticking a progress bar.
fn evaluate(problems: &[DesignProblem], jobs: &[(usize, Vec<f64>)], what: &str) -> Vec<Evaluation> {
    let pb = bar(jobs.len() as u64, what);
    let out = studies::evaluate_jobs(problems, jobs, &mut |done| pb.set_position(done as u64));
    pb.finish_and_clear();
    out
}

/// `--shard i/n`: 0-based shard i of n.
fn parse_shard(spec: &str) -> Result<(usize, usize)> {
    let parsed = spec
        .split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
    let (i, n): (usize, usize) = parsed.ok_or_else(|| anyhow!("--shard: {spec:?} should be i/n, e.g. 0/4"))?;
    if i >= n {
        return Err(anyhow!(
            "--shard: shard {i} does not exist among {n} (shards are numbered 0 to {})",
            n.saturating_sub(1)
        ));
    }
    Ok((i, n))
}

fn source(a: &StudyArgs) -> Result<Source> {
    match &a.shard {
        None => Ok(Source::Compute),
        Some(spec) => parse_shard(spec).map(|(i, n)| Source::Shard(i, n)),
    }
}

fn eval_json(e: &Evaluation) -> Value {
    let num = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
    json!([
        e.cost,
        e.feasible,
        e.lifted_off,
        num(e.jump_height),
        num(e.com_rise),
        num(e.liftoff_time),
        num(e.air_used),
        num(e.peak_pressure_gauge)
    ])
}

fn eval_from_json(v: &Value) -> Option<Evaluation> {
    let a = v.as_array().filter(|a| a.len() == 8)?;
    let f = |i: usize| a[i].as_f64().unwrap_or(f64::NAN);
    Some(Evaluation {
        cost: a[0].as_f64()?,
        feasible: a[1].as_bool()?,
        lifted_off: a[2].as_bool()?,
        jump_height: f(3),
        com_rise: f(4),
        liftoff_time: f(5),
        air_used: f(6),
        peak_pressure_gauge: f(7),
    })
}

/// Evaluate a sweep's jobs as the source says; `None` after writing a shard's part file
/// (the study then stops: `design merge` reports it).
fn run_jobs(study: &str, a: &StudyArgs, sweep: &SweepJobs, src: Source, dir: &Path) -> Result<Option<Vec<Evaluation>>> {
    let jobs = &sweep.jobs;
    let eval_range = |range: std::ops::Range<usize>| evaluate(&sweep.problems, &jobs[range], study);
    match src {
        Source::Compute => Ok(Some(eval_range(0..jobs.len()))),
        Source::Merged(e) if e.len() == jobs.len() => Ok(Some(e)),
        Source::Merged(e) => Err(anyhow!(
            "the parts hold {} evaluations but the study has {}",
            e.len(),
            jobs.len()
        )),
        Source::Shard(i, n) => {
            let range = shard_range(jobs.len(), i, n).map_err(|e| anyhow!("--shard: {e}"))?;
            let evals = eval_range(range.clone());
            let part = json!({"study": study, "points": a.points, "shard": [i, n], "range": [range.start, range.end],
                "total": jobs.len(), "evaluations": evals.iter().map(eval_json).collect::<Vec<_>>()});
            let path = dir.join(format!("{study}.part-{i}-of-{n}.json"));
            write_json(&path, &part)?;
            println!(
                "wrote {} ({} of {} evaluations); combine all parts with `pamkit design merge`",
                path.display(),
                range.len(),
                jobs.len()
            );
            Ok(None)
        }
    }
}
fn merge(setup: &StudySetup, m: &MergeArgs) -> Result<()> {
    let mut parts = Vec::new();
    for p in &m.parts {
        let text = std::fs::read_to_string(p).map_err(|e| anyhow!("cannot read {}: {e}", p.display()))?;
        let v: Value = serde_json::from_str(&text).map_err(|e| anyhow!("{} is not a part file: {e}", p.display()))?;
        parts.push((p.display().to_string(), v));
    }
    let study = parts[0].1["study"].as_str().unwrap_or("").to_string();
    if parts[0].1["kind"] == "swarm" {
        return merge_swarms(setup, m, &study, &parts);
    }
    let points = parts[0].1["points"].as_u64().unwrap_or(0) as usize;
    let total = parts[0].1["total"].as_u64().unwrap_or(0) as usize;
    let mut pieces = Vec::new();
    for (name, v) in &parts {
        if v["study"] != study.as_str()
            || v["points"].as_u64() != Some(points as u64)
            || v["total"].as_u64() != Some(total as u64)
        {
            return Err(anyhow!(
                "{name}: not a part of the same {study} study (points {points}, {total} evaluations)"
            ));
        }
        let start = v["range"][0].as_u64().ok_or_else(|| anyhow!("{name}: no range"))? as usize;
        let evals: Option<Vec<Evaluation>> = v["evaluations"]
            .as_array()
            .map(|a| a.iter().map(eval_from_json).collect())
            .unwrap_or(None);
        pieces.push((
            start,
            evals.ok_or_else(|| anyhow!("{name}: malformed evaluations"))?,
            name.clone(),
        ));
    }
    pieces.sort_by_key(|p| p.0);
    let mut all = Vec::with_capacity(total);
    for (start, evals, name) in pieces {
        if start != all.len() {
            return Err(anyhow!(
                "{name}: starts at evaluation {start} but the parts before end at {} — a shard is missing or repeated",
                all.len()
            ));
        }
        all.extend(evals);
    }
    if all.len() != total {
        return Err(anyhow!(
            "the parts cover {} of {total} evaluations — a shard is missing",
            all.len()
        ));
    }
    let a = StudyArgs {
        points,
        shard: None,
        out: m.out.clone(),
    };
    match study.as_str() {
        "stiffness" => stiffness(setup, &a, Source::Merged(all)),
        "timing" => timing(setup, &a, Source::Merged(all)),
        "pulley" => pulley(setup, &a, Source::Merged(all)),
        other => Err(anyhow!(
            "part files name the study {other:?}: expected stiffness, timing or pulley"
        )),
    }
}

/// Combine swarm part files: every restart once; the best restart's design is re-scored and
/// the study writes its outputs as if it had run them all.
fn merge_swarms(setup: &StudySetup, m: &MergeArgs, study: &str, parts: &[(String, Value)]) -> Result<()> {
    let head = &parts[0].1;
    let get = |v: &Value, k: &str| v[k].as_u64().ok_or_else(|| anyhow!("part file without {k}"));
    let (particles, iterations, seed, restarts) = (
        get(head, "particles")?,
        get(head, "iterations")?,
        get(head, "seed")?,
        get(head, "restarts")?,
    );
    let mut runs: Vec<(u64, SwarmOutcome)> = Vec::new();
    for (name, v) in parts {
        if v["study"] != study
            || get(v, "particles")? != particles
            || get(v, "seed")? != seed
            || get(v, "restarts")? != restarts
            || get(v, "iterations")? != iterations
        {
            return Err(anyhow!("{name}: not a part of the same {study} swarm"));
        }
        for r in v["runs"].as_array().ok_or_else(|| anyhow!("{name}: no runs"))? {
            let restart = r["restart"].as_u64().ok_or_else(|| anyhow!("{name}: bad run"))?;
            if runs.iter().any(|(x, _)| *x == restart) {
                return Err(anyhow!("{name}: restart {restart} appears twice"));
            }
            let best: Vec<f64> =
                serde_json::from_value(r["best"].clone()).map_err(|_| anyhow!("{name}: bad design"))?;
            let history: Vec<(f64, f64)> = serde_json::from_value(r["history"].clone()).unwrap_or_default();
            let placeholder = Evaluation {
                cost: r["cost"].as_f64().unwrap_or(f64::INFINITY),
                feasible: false,
                lifted_off: false,
                jump_height: f64::NAN,
                com_rise: f64::NAN,
                liftoff_time: f64::NAN,
                air_used: f64::NAN,
                peak_pressure_gauge: f64::NAN,
            };
            runs.push((
                restart,
                SwarmOutcome {
                    best,
                    eval: placeholder,
                    history,
                    evaluations: r["evaluations"].as_u64().unwrap_or(0) as usize,
                    stopped_early: r["stopped_early"].as_bool().unwrap_or(false),
                },
            ));
        }
    }
    if runs.len() as u64 != restarts {
        return Err(anyhow!(
            "the parts hold {} of {restarts} restarts — a shard is missing",
            runs.len()
        ));
    }
    let mut best = best_restart(runs)?;
    let p = match study {
        "cam" => CamStudy::problem(setup)?,
        "combined" => CombinedStudy::problem(setup)?,
        other => {
            return Err(anyhow!(
                "swarm part files name the study {other:?}: expected cam or combined"
            ));
        }
    };
    if best.best.len() != p.variables.len() {
        return Err(anyhow!(
            "the best design of the parts has {} values but the {study} study has {} variables",
            best.best.len(),
            p.variables.len()
        ));
    }
    best.eval = p.evaluate(&mut p.scratch(), &best.best);
    let a = PsoArgs {
        particles: particles as usize,
        iterations: iterations as usize,
        seed,
        out: m.out.clone(),
        checkpoint: None,
        resume: None,
        restarts: restarts as usize,
        shard: None,
        merged: Some(best),
    };
    match study {
        "cam" => cam(setup, &a),
        _ => combined(setup, &a),
    }
}

/// One row per evaluation: the design's variables, then what the jump did.
fn evaluation_csv(problem: &DesignProblem, jobs: &[(usize, Vec<f64>)], evals: &[Evaluation]) -> String {
    let mut s: Vec<String> = problem.variables.iter().map(DesignVariable::column).collect();
    s.extend(
        [
            "lifted_off",
            "jump_height_m",
            "com_rise_m",
            "liftoff_time_s",
            "air_used_kg",
            "peak_pressure_kPa",
            "cost",
        ]
        .iter()
        .map(|x| x.to_string()),
    );
    let mut text = s.join(",");
    text.push('\n');
    for ((_, x), e) in jobs.iter().zip(evals) {
        for v in x {
            let _ = write!(text, "{v},");
        }
        let _ = writeln!(
            text,
            "{},{},{},{},{},{},{}",
            u8::from(e.lifted_off),
            e.jump_height,
            e.com_rise,
            e.liftoff_time,
            e.air_used,
            e.peak_pressure_gauge * 1e-3,
            e.cost
        );
    }
    text
}

/// A swarm's progress: (iteration, best so far) per line.
fn history_csv(header: &str, history: &[(f64, f64)]) -> String {
    let mut csv = format!("{header}\n");
    for (i, h) in history {
        let _ = writeln!(csv, "{i},{h}");
    }
    csv
}

/// The library's findings as summary.json entries (`value` null when there is none).
fn findings_json(findings: &[Finding]) -> Value {
    findings
        .iter()
        .map(|f| {
            json!({"study": f.study, "finding": f.finding, "thesis": f.thesis, "ours": f.ours,
                   "value": f.value.filter(|v| v.is_finite()), "verdict": f.verdict()})
        })
        .collect()
}

/// "82 N/cm tendons": the robot's own tendon stiffness, as the plots name it.
fn own_tendons(setup: &StudySetup) -> String {
    format!("{:.0} N/cm tendons", setup.true_stiffness() / 100.0)
}

/// The study jump's source pressure, kPa gauge.
fn source_kpa(setup: &StudySetup) -> f64 {
    setup
        .scenario
        .source_pressure
        .map_or(f64::NAN, pamkit::units::abs_to_gauge)
        * 1e-3
}

fn finish(dir: &Path, name: &str, csv: String, svg: String, summary: Value) -> Result<()> {
    write_atomic(&dir.join(format!("{name}.csv")), csv.as_bytes())?;
    write_atomic(&dir.join(format!("{name}.svg")), svg.as_bytes())?;
    write_json(&dir.join("summary.json"), &summary)?;
    let shown = if summary["findings"].as_array().is_some_and(|f| !f.is_empty()) {
        &summary["findings"]
    } else {
        &summary["best"]
    };
    println!("{}", serde_json::to_string_pretty(shown)?);
    println!("wrote {0}/{name}.csv, {name}.svg and summary.json", dir.display());
    Ok(())
}

fn stiffness(setup: &StudySetup, a: &StudyArgs, src: Source) -> Result<()> {
    let dir = out_dir(&a.out, "stiffness")?;
    let jobs = StiffnessStudy::jobs(setup, a.points)?;
    let Some(evals) = run_jobs("stiffness", a, &jobs, src, &dir)? else {
        return Ok(());
    };
    let st = StiffnessStudy::analyze(setup, &jobs, evals);
    let n = st.axis.len();
    let to_n_cm = |k: f64| k / 100.0;
    // z[iy][ix]: x = hip stiffness, y = knee stiffness (the grid varies hip slowest).
    let z: Vec<Vec<f64>> = (0..n)
        .map(|iy| (0..n).map(|ix| st.heights[ix * n + iy]).collect())
        .collect();
    let axis_n_cm: Vec<f64> = st.axis.iter().map(|&k| to_n_cm(k)).collect();
    let mut plot = ContourPlot::new(
        &format!(
            "Jump height over hip and knee tendon stiffness ({:.1} cm pulleys, {:.0} kPa)",
            setup.pulley_radius * 100.0,
            source_kpa(setup)
        ),
        "hip tendon stiffness (N/cm)",
        "knee tendon stiffness (N/cm)",
        "jump height (m)",
        axis_n_cm.clone(),
        axis_n_cm,
        z,
    )
    .x_scale(Scale::Log10)
    .y_scale(Scale::Log10);
    if let Some(i) = st.best {
        plot = plot.marker(Marker::new(
            to_n_cm(st.points[i][0]),
            to_n_cm(st.points[i][1]),
            "maximum",
        ));
    }
    let optimum = st.best.map(|i| {
        json!({"hip_N_cm": to_n_cm(st.points[i][0]), "knee_N_cm": to_n_cm(st.points[i][1]), "jump_height_m": st.heights[i]})
    });
    let summary = json!({
        "study": "stiffness", "grid": [n, n], "evaluations": st.evals.len(), "optimum": optimum,
        "findings": findings_json(&st.findings()),
    });
    finish(
        &dir,
        "stiffness",
        evaluation_csv(&jobs.problems[0], &jobs.jobs, &st.evals),
        plot.to_svg(),
        summary,
    )
}

fn timing(setup: &StudySetup, a: &StudyArgs, src: Source) -> Result<()> {
    let dir = out_dir(&a.out, "timing")?;
    let jobs = TimingStudy::jobs(setup, a.points)?;
    let Some(evals) = run_jobs("timing", a, &jobs, src, &dir)? else {
        return Ok(());
    };
    let st = TimingStudy::analyze(setup, &jobs, evals);
    let mut plot = LinePlot::new(
        "Jump height against hip activation offset (150 ms inflation)",
        "hip activation offset (ms; negative: hips first)",
        "jump height (m)",
    );
    let mut csv = String::new();
    let n = st.offsets.len();
    for (c, case) in st.cases.iter().enumerate() {
        let _ = writeln!(csv, "# {}", case.label);
        csv.push_str(&evaluation_csv(
            &jobs.problems[c],
            &jobs.jobs[c * n..(c + 1) * n],
            &case.evals,
        ));
        plot = plot.series(Series::new(&case.label, case.series.clone()));
    }
    let results: Vec<Value> = st
        .cases
        .iter()
        .map(|c| {
            json!({"tendons": c.label, "tendon_stiffness_N_m": c.tendon_stiffness, "best_offset_ms": c.best.map(|b| b.0),
                   "best_jump_height_m": c.best.map(|b| b.1),
                   "within_2_percent_ms": [c.window.map(|w| w.0), c.window.map(|w| w.1)]})
        })
        .collect();
    let summary = json!({
        "study": "timing", "offsets_ms": st.offsets.iter().map(|o| o * 1e3).collect::<Vec<_>>(), "results": results,
        "findings": findings_json(&st.findings()),
    });
    finish(&dir, "timing", csv, plot.to_svg(), summary)
}

fn pulley(setup: &StudySetup, a: &StudyArgs, src: Source) -> Result<()> {
    let dir = out_dir(&a.out, "pulley")?;
    let jobs = PulleyStudy::jobs(setup, a.points)?;
    let Some(evals) = run_jobs("pulley", a, &jobs, src, &dir)? else {
        return Ok(());
    };
    let st = PulleyStudy::analyze(setup, &jobs, evals);
    let mut plot = LinePlot::new(
        &format!("Jump height against pulley radius (all joints, {})", own_tendons(setup)),
        "pulley radius (cm)",
        "jump height (m)",
    )
    .series(Series::new("jump height", st.series.clone()));
    if let Some((r, h)) = st.best {
        plot = plot.marker(Marker::new(r, h, "best"));
    }
    let summary = json!({
        "study": "pulley", "evaluations": st.evals.len(),
        "best_radius_cm": st.best.map(|b| b.0), "best_jump_height_m": st.best.map(|b| b.1),
        "findings": findings_json(&st.findings()),
    });
    finish(
        &dir,
        "pulley",
        evaluation_csv(&jobs.problems[0], &jobs.jobs, &st.evals),
        plot.to_svg(),
        summary,
    )
}

fn cam(setup: &StudySetup, a: &PsoArgs) -> Result<()> {
    let dir = out_dir(&a.out, "cam")?;
    let p = CamStudy::problem(setup)?;
    let Some(outcome) = swarm(&p, a, "cam PSO", "cam")? else {
        return Ok(());
    };
    // The best single pulley for comparison (thesis Fig. 6.15).
    let pulleys = CamStudy::pulley_jobs(setup)?;
    let pe = evaluate(&pulleys.problems, &pulleys.jobs, "pulley reference");
    let st = CamStudy::analyze(setup, outcome, &pulleys, &pe);
    let SwarmOutcome {
        best,
        eval,
        history,
        evaluations,
        stopped_early,
    } = &st.swarm;
    let plot = LinePlot::new(
        "Cam particle swarm: best jump height per iteration",
        "iteration",
        "best jump height (m)",
    )
    .series(Series::new("best so far", history.clone()));
    let summary = json!({
        "study": "cam", "particles": a.particles, "iterations": a.iterations, "seed": a.seed, "evaluations": evaluations,
        "stopped_early": stopped_early, "restarts": a.restarts.max(1),
        "best": {"hip_r0_cm": best[0] * 100.0, "hip_slope_cm_per_rad": best[1] * 100.0, "knee_r0_cm": best[2] * 100.0,
                 "knee_slope_cm_per_rad": best[3] * 100.0, "jump_height_m": eval.jump_height},
        "best_pulley": st.best_pulley.map(|(r, h)| json!({"radius_cm": r * 100.0, "jump_height_m": h})),
        "findings": findings_json(&st.findings()),
    });
    finish(
        &dir,
        "cam",
        history_csv("iteration,best_jump_height_m", history),
        plot.to_svg(),
        summary,
    )
}

fn swarm_settings(particles: usize, iterations: usize, seed: u64) -> PsoSettings {
    PsoSettings {
        particles,
        iterations,
        seed,
        ..PsoSettings::default()
    }
}

/// Run the study's swarms: one, several independent restarts (the best wins), or one shard of
/// the restarts (then `None` after writing a part file). A merged outcome short-cuts all that.
fn swarm(p: &DesignProblem, a: &PsoArgs, what: &str, study: &str) -> Result<Option<SwarmOutcome>> {
    if let Some(m) = &a.merged {
        return Ok(Some(m.clone()));
    }
    let restarts = a.restarts.max(1);
    if restarts > 1 && (a.checkpoint.is_some() || a.resume.is_some()) {
        return Err(anyhow!(
            "--checkpoint and --resume work with one swarm: drop --restarts (or use --shard to split restarts)"
        ));
    }
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let range = match shard {
        Some((i, n)) => shard_range(restarts, i, n).map_err(|e| anyhow!("--shard: {e}"))?,
        None => 0..restarts,
    };
    let mut runs = Vec::new();
    for r in range.clone() {
        let settings = swarm_settings(a.particles, a.iterations, a.seed + r as u64);
        let label = if restarts > 1 {
            format!("{what} (restart {r})")
        } else {
            what.to_string()
        };
        let outcome = swarm_once(
            p,
            &settings,
            a.checkpoint.as_deref(),
            a.resume.as_deref(),
            &label,
            study,
        )?;
        runs.push((r, outcome));
    }
    if let Some((i, n)) = shard {
        let dir = out_dir(&a.out, study)?;
        let path = dir.join(format!("{study}.swarm-part-{i}-of-{n}.json"));
        let part = json!({"study": study, "kind": "swarm", "particles": a.particles, "iterations": a.iterations, "seed": a.seed,
            "restarts": restarts, "shard": [i, n], "range": [range.start, range.end],
            "runs": runs.iter().map(|(r, o)| json!({"restart": r, "best": o.best, "cost": o.eval.cost, "history": o.history,
                "evaluations": o.evaluations, "stopped_early": o.stopped_early})).collect::<Vec<_>>()});
        write_json(&path, &part)?;
        println!(
            "wrote {} (restarts {}..{} of {restarts}); combine all parts with `pamkit design merge`",
            path.display(),
            range.start,
            range.end
        );
        return Ok(None);
    }
    best_restart(runs).map(Some)
}

/// The lowest-cost restart (the lower restart on a tie), counting every restart's simulations.
fn best_restart<R: Ord>(runs: Vec<(R, SwarmOutcome)>) -> Result<SwarmOutcome> {
    let total: usize = runs.iter().map(|(_, o)| o.evaluations).sum();
    let (_, mut best) = runs
        .into_iter()
        .min_by(|x, y| x.1.eval.cost.total_cmp(&y.1.eval.cost).then(x.0.cmp(&y.0)))
        .ok_or_else(|| anyhow!("no swarm ran"))?;
    best.evaluations = total;
    Ok(best)
}

/// One swarm of the library's runner with a progress bar, checkpoints and Ctrl-C (which stops
/// after the current iteration; the outcome is then the best design so far).
fn swarm_once(
    p: &DesignProblem,
    settings: &PsoSettings,
    checkpoint: Option<&Path>,
    resume: Option<&Path>,
    what: &str,
    study: &str,
) -> Result<SwarmOutcome> {
    catch_ctrl_c();
    let start = resume.map(|path| state_from_json(path, study, settings)).transpose()?;
    let pb = bar((settings.particles * settings.iterations) as u64, what);
    let mut checkpoint_error = None;
    let outcome = run_swarm(p, settings, start, |st| {
        pb.set_position(st.evaluations as u64);
        if let Some(path) = checkpoint
            && let Err(e) = write_json(path, &state_json(study, settings, st))
        {
            checkpoint_error = Some(e);
            return false;
        }
        !STOP.load(std::sync::atomic::Ordering::SeqCst)
    })
    .map_err(|e| anyhow!("{e}"))?;
    pb.finish_and_clear();
    if let Some(e) = checkpoint_error {
        return Err(e.context("--checkpoint"));
    }
    Ok(outcome)
}

fn muscle_length(setup: &StudySetup, a: &MuscleLengthArgs) -> Result<()> {
    let dir = out_dir(&a.out, "muscle-length")?;
    let settings = swarm_settings(a.particles, a.iterations, a.seed);
    let mut rows = Vec::new();
    let mut csv = String::from(
        "length_scale,best_pulley_radius_m,pulley_jump_height_m,hip_r0_m,hip_slope_m_per_rad,knee_r0_m,knee_slope_m_per_rad,cam_jump_height_m,cam_gain_percent\n",
    );
    for &scale in &MUSCLE_LENGTH_SCALES {
        let p = MuscleLengthStudy::problems(setup, scale)?;
        let pe = evaluate(&p.pulleys.problems, &p.pulleys.jobs, &format!("{scale}× pulleys"));
        let cams = swarm_once(
            &p.cams,
            &settings,
            None,
            None,
            &format!("{scale}× cams"),
            "muscle-length",
        )?;
        let row = MuscleLengthStudy::row(setup, &p, &pe, &cams);
        let (b, h) = (&row.cams.0, row.cams.1);
        let _ = writeln!(
            csv,
            "{scale},{},{},{},{},{},{},{h},{}",
            row.pulley.0,
            row.pulley.1,
            b[0],
            b[1],
            b[2],
            b[3],
            row.gain()
        );
        rows.push(row);
    }
    let plot = LinePlot::new(
        &format!(
            "Jump height against muscle length ({}, {:.0} kPa)",
            own_tendons(setup),
            source_kpa(setup)
        ),
        "muscle length (× nominal 21 cm)",
        "jump height (m)",
    )
    .series(Series::new(
        "best pulley",
        rows.iter().map(|r| (r.scale, r.pulley.1)).collect(),
    ))
    .series(Series::new(
        "best cams",
        rows.iter().map(|r| (r.scale, r.cams.1)).collect(),
    ));
    let results: Vec<Value> = rows
        .iter()
        .map(|r| {
            json!({"length_scale": r.scale, "pulley_jump_height_m": r.pulley.1, "cam_jump_height_m": r.cams.1,
                   "cam_gain_percent": r.gain()})
        })
        .collect();
    let st = MuscleLengthStudy { rows };
    let summary = json!({
        "study": "muscle-length", "particles": a.particles, "iterations": a.iterations, "seed": a.seed,
        "results": results, "findings": findings_json(&st.findings()),
    });
    finish(&dir, "muscle_length", csv, plot.to_svg(), summary)
}

fn combined(setup: &StudySetup, a: &PsoArgs) -> Result<()> {
    let dir = out_dir(&a.out, "combined")?;
    let p = CombinedStudy::problem(setup)?;
    let Some(outcome) = swarm(&p, a, "combined PSO", "combined")? else {
        return Ok(());
    };
    let st = CombinedStudy::analyze(setup, outcome);
    let SwarmOutcome {
        best,
        eval,
        history,
        evaluations,
        stopped_early,
    } = &st.swarm;
    let plot = LinePlot::new(
        "Combined particle swarm: best jump height per iteration",
        "iteration",
        "best jump height (m)",
    )
    .series(Series::new("best so far", history.clone()));
    let summary = json!({
        "study": "combined", "particles": a.particles, "iterations": a.iterations, "seed": a.seed, "evaluations": evaluations,
        "stopped_early": stopped_early, "restarts": a.restarts.max(1),
        "best": {"hip_stiffness_N_cm": best[0] / 100.0, "knee_stiffness_N_cm": best[1] / 100.0,
                 "hip_cam_cm": [best[2] * 100.0, best[3] * 100.0], "knee_cam_cm": [best[4] * 100.0, best[5] * 100.0],
                 "hip_offset_ms": best[6] * 1e3, "jump_height_m": eval.jump_height},
        "findings": findings_json(&st.findings()),
    });
    finish(
        &dir,
        "combined",
        history_csv("iteration,best_jump_height_m", history),
        plot.to_svg(),
        summary,
    )
}

/// The general swarm: a study file names the variables, bounds, objective and constraints.
fn pso_file(setup: &StudySetup, a: &PsoFileArgs) -> Result<()> {
    use pamkit::units::{self, Dimension};
    let robot = &setup.robot;
    let name = a.study.display().to_string();
    let text = std::fs::read_to_string(&a.study).map_err(|e| anyhow!("cannot read {name}: {e}"))?;
    let root: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| anyhow!("{name}: {}", e.to_string().trim().replace('\n', " ")))?;
    let err = |key: &str, msg: String| anyhow!("{name}: {key}: {msg}");
    for k in root.keys() {
        if ![
            "name",
            "tendon_stiffness",
            "objective",
            "constraints",
            "swarm",
            "variable",
        ]
        .contains(&k.as_str())
        {
            return Err(err(
                k,
                "unknown key: expected name, tendon_stiffness, objective, constraints, swarm, variable".into(),
            ));
        }
    }
    let quantity = |v: &toml::Value, key: &str, dim: Dimension| -> Result<f64> {
        match v {
            toml::Value::String(s) => units::parse(s, dim).map_err(|e| err(key, e.to_string())),
            toml::Value::Integer(i) => Ok(*i as f64),
            toml::Value::Float(f) => Ok(*f),
            _ => Err(err(
                key,
                format!("expected a {} such as \"4 cm\" or a bare SI number", dim.name()),
            )),
        }
    };
    let study = root.get("name").and_then(|v| v.as_str()).unwrap_or("pso").to_string();
    let k = match root.get("tendon_stiffness") {
        Some(v) => quantity(v, "tendon_stiffness", Dimension::Stiffness)?,
        None => setup.true_stiffness(),
    };
    let objective = match root.get("objective").and_then(|v| v.as_str()).unwrap_or("jump_height") {
        "jump_height" => Objective::JumpHeight,
        "com_rise" => Objective::ComRise,
        "liftoff_time" => Objective::LiftoffTime,
        "peak_power" => Objective::PeakPower,
        "air_used" => Objective::AirUsed,
        other => {
            return Err(err(
                "objective",
                format!("{other:?}: expected jump_height, com_rise, liftoff_time, peak_power or air_used"),
            ));
        }
    };
    let mut constraints = Constraints::default();
    if let Some(c) = root.get("constraints").and_then(|v| v.as_table()) {
        for (key, v) in c {
            match key.as_str() {
                "max_pressure" => {
                    let p = quantity(v, "constraints.max_pressure", Dimension::Pressure)?;
                    constraints.max_pressure_gauge = Some(units::abs_to_gauge(p));
                }
                "no_slip" => {
                    constraints.no_slip = v
                        .as_bool()
                        .ok_or_else(|| err("constraints.no_slip", "expected true or false".into()))?
                }
                other => {
                    return Err(err(
                        &format!("constraints.{other}"),
                        "unknown key: expected max_pressure, no_slip".into(),
                    ));
                }
            }
        }
    }
    let swarm_t = root.get("swarm").and_then(|v| v.as_table());
    let int = |key: &str, default: u64| -> Result<u64> {
        match swarm_t.and_then(|t| t.get(key)) {
            None => Ok(default),
            Some(v) => v
                .as_integer()
                .filter(|&i| i > 0)
                .map(|i| i as u64)
                .ok_or_else(|| err(&format!("swarm.{key}"), "expected a positive whole number".into())),
        }
    };
    let settings = swarm_settings(
        int("particles", 5000)? as usize,
        int("iterations", 50)? as usize,
        int("seed", 1)?,
    );
    let list = root
        .get("variable")
        .and_then(|v| v.as_array())
        .ok_or_else(|| err("variable", "missing: expected [[variable]] entries".into()))?;
    let mut variables = Vec::new();
    for (i, v) in list.iter().enumerate() {
        let key = format!("variable[{i}]");
        let t = v.as_table().ok_or_else(|| err(&key, "expected a table".into()))?;
        let (parameter, dim) = match t.get("parameter").and_then(|x| x.as_str()).unwrap_or("") {
            "cam_r0" => (Parameter::CamR0, Dimension::Length),
            "cam_slope" => (Parameter::CamSlope, Dimension::Slope),
            "pulley_radius" => (Parameter::PulleyRadius, Dimension::Length),
            "tendon_stiffness" => (Parameter::TendonStiffness, Dimension::Stiffness),
            "valve_open" => (Parameter::ValveOpen, Dimension::Time),
            "inflation_duration" => (Parameter::InflationDuration, Dimension::Time),
            "hip_offset" => (Parameter::HipOffset, Dimension::Time),
            "length_scale" => (Parameter::LengthScale, Dimension::Dimensionless),
            "source_pressure" => (Parameter::SourcePressure, Dimension::Pressure),
            other => {
                return Err(err(
                    &format!("{key}.parameter"),
                    format!(
                        "{other:?}: expected cam_r0, cam_slope, pulley_radius, tendon_stiffness, valve_open, inflation_duration, hip_offset, length_scale or source_pressure"
                    ),
                ));
            }
        };
        let group = match t.get("joints").and_then(|x| x.as_str()).unwrap_or("all") {
            "all" => JointGroup::All,
            "hips" => JointGroup::Hips,
            "knees" => JointGroup::Knees,
            j if robot.actuation.actuators.iter().any(|x| x.joint == j) => JointGroup::Joint(j.to_string()),
            other => {
                return Err(err(
                    &format!("{key}.joints"),
                    format!("{other:?}: expected all, hips, knees or a muscle-driven joint"),
                ));
            }
        };
        let bound_of = |k: &str| {
            t.get(k)
                .ok_or_else(|| err(&format!("{key}.{k}"), "missing".into()))
                .and_then(|x| quantity(x, &format!("{key}.{k}"), dim))
        };
        let (lo, hi) = (bound_of("min")?, bound_of("max")?);
        let log = t.get("log").and_then(|x| x.as_bool()).unwrap_or(false);
        let bound = if log { Bound::log(lo, hi) } else { Bound::linear(lo, hi) };
        bound.validate(i).map_err(|e| err(&key, e.to_string()))?;
        variables.push(studies::var(parameter, group, bound));
    }
    let dir = out_dir(&a.out, &study)?;
    let p = DesignProblem {
        objective,
        constraints,
        ..setup.problem(k, variables)?
    };
    let SwarmOutcome {
        best,
        eval,
        history,
        evaluations,
        stopped_early,
    } = swarm_once(
        &p,
        &settings,
        a.checkpoint.as_deref(),
        a.resume.as_deref(),
        &format!("{study} PSO"),
        &study,
    )?;
    let plot = LinePlot::new(
        &format!("{study}: best objective per iteration"),
        "iteration",
        "best −cost (the jump height in m, by default)",
    )
    .series(Series::new("best so far", history.clone()));
    let csv = history_csv("iteration,best_objective", &history);
    let design: serde_json::Map<String, Value> = p
        .variables
        .iter()
        .zip(&best)
        .map(|(v, x)| (v.column(), json!(x)))
        .collect();
    let summary = json!({
        "study": study, "objective": objective.name(), "particles": settings.particles, "iterations": settings.iterations,
        "seed": settings.seed, "evaluations": evaluations, "stopped_early": stopped_early, "best_design": design,
        "best": {"cost": eval.cost, "feasible": eval.feasible, "jump_height_m": eval.jump_height, "com_rise_m": eval.com_rise,
                 "liftoff_time_s": eval.liftoff_time, "air_used_kg": eval.air_used, "peak_pressure_kPa": eval.peak_pressure_gauge * 1e-3},
        "findings": [],
    });
    finish(&dir, &study, csv, plot.to_svg(), summary)
}

fn knee_exo(a: &KneeExoArgs) -> Result<()> {
    use pamkit::design::{ExoCurve, knee_exo_study};
    let dir = out_dir(&a.out, "knee-exo")?;
    let p = pamkit::units::parse(&a.pressure, pamkit::units::Dimension::Pressure)
        .map_err(|e| anyhow!("--pressure: {e}"))?;
    let g = pamkit::units::abs_to_gauge(p);
    if g <= 0.0 {
        return Err(anyhow!("--pressure: {:?} must be above atmospheric", a.pressure));
    }
    let st = knee_exo_study(g).map_err(|e| anyhow!("{e}"))?;
    let curve = |c: &ExoCurve| {
        Series::new(
            &c.label,
            c.flexion_deg.iter().copied().zip(c.torque.iter().copied()).collect(),
        )
    };
    let mut by_angle = LinePlot::new(
        "Knee exoskeleton: 5 cm lever at several mounting angles",
        "knee flexion (deg)",
        "assistance torque (N·m)",
    )
    .legend(LegendPos::Best)
    .series(curve(&st.pulley));
    for c in &st.by_angle {
        by_angle = by_angle.series(curve(c));
    }
    let mut by_length = LinePlot::new(
        "Knee exoskeleton: levers of several lengths at 0° mounting",
        "knee flexion (deg)",
        "assistance torque (N·m)",
    )
    .legend(LegendPos::Best)
    .series(curve(&st.pulley));
    for c in &st.by_length {
        by_length = by_length.series(curve(c));
    }
    let all: Vec<&ExoCurve> = std::iter::once(&st.pulley)
        .chain(&st.by_angle)
        .chain(&st.by_length)
        .chain([&st.best])
        .collect();
    let mut csv = String::from("design,flexion_deg,torque_N_m\n");
    for c in &all {
        for (q, t) in c.flexion_deg.iter().zip(&c.torque) {
            let _ = writeln!(csv, "\"{}\",{q},{t}", c.label);
        }
    }
    let row = |c: &ExoCurve| {
        json!({"design": c.label, "mean_torque_20_to_0_N_m": c.mean_torque_20_to_0, "peak_torque_N_m": c.peak_torque,
        "peak_flexion_deg": c.peak_flexion_deg, "muscles_never_stretched": c.keeps_muscle_unstretched()})
    };
    let summary = json!({
        "study": "knee-exo", "pressure_kPa_gauge": g * 1e-3,
        "assumptions": "mesh muscles, two in series (one chain = length scale 2) and two chains in parallel, attached unpressurized at 90° flexion, inextensible, muscle anchor 0.3 m up the thigh",
        "pulley": row(&st.pulley), "by_angle": st.by_angle.iter().map(row).collect::<Vec<_>>(), "by_length": st.by_length.iter().map(row).collect::<Vec<_>>(),
        "best": row(&st.best), "best_if_muscles_may_stretch": row(&st.best_unconstrained),
        "findings": findings_json(&knee_exo_findings(&st)),
    });
    write_atomic(&dir.join("knee_exo_by_angle.svg"), by_angle.to_svg().as_bytes())?;
    finish(&dir, "knee_exo", csv, by_length.to_svg(), summary)
}
