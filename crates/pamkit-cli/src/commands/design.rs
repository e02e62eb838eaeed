//! `pamkit design <study>`: the thesis' design studies of the jumping robot (ch. 6) —
//! tendon stiffness, activation timing, pulley radius and linear cams — each writing a
//! CSV of every evaluation, an SVG plot and a summary that sets the thesis' finding beside ours.

use crate::output::{OutDir, ensure_writable_file, write_atomic, write_csv_text, write_json, write_json_text};
use anyhow::{Result, anyhow};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::design::studies::muscle_length::MUSCLE_LENGTH_SCALES;
use pamkit::design::studies::{
    self, CamStudy, CombinedStudy, Merged, MuscleLengthStudy, PartFile, PulleyStudy, Shard, StiffnessStudy, StudyFile,
    SwarmOutcome, SwarmPart, SweepJobs, SweepPart, TimingStudy, best_of_restarts, checkpoint_json, evaluation_csv,
    findings_json, history_csv, knee_exo_findings, load_checkpoint, merge_parts, run_swarm,
};
use pamkit::design::{DesignProblem, Evaluation, PsoSettings, StudySetup};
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
    /// Simulate one shard and write a part file.
    Shard(Shard),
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

/// Open the study's output folder (`--out`, default `pamkit-out/design/<study>`): checked now,
/// before any evaluation, and staged until `commit` (see `crate::output`).
fn out_dir(given: &Option<PathBuf>, study: &str) -> Result<OutDir> {
    let d = given
        .clone()
        .unwrap_or_else(|| PathBuf::from("pamkit-out/design").join(study));
    OutDir::create("--out", &d)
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
fn parse_shard(spec: &str) -> Result<Shard> {
    Shard::parse(spec).map_err(|e| anyhow!("--shard: {e}"))
}

fn source(a: &StudyArgs) -> Result<Source> {
    match &a.shard {
        None => Ok(Source::Compute),
        Some(spec) => parse_shard(spec).map(Source::Shard),
    }
}

/// Evaluate a sweep's jobs as the source says; `None` after writing a shard's part file
/// (the study then stops: `design merge` reports it).
fn run_jobs(
    study: &str,
    a: &StudyArgs,
    sweep: &SweepJobs,
    src: Source,
    dir: &OutDir,
) -> Result<Option<Vec<Evaluation>>> {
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
        Source::Shard(shard) => {
            let range = shard.range(jobs.len()).map_err(|e| anyhow!("--shard: {e}"))?;
            let evals = eval_range(range.clone());
            let part = SweepPart::new(study, a.points, shard, range.clone(), jobs.len(), &evals);
            let name = shard.file_name(study, "part");
            write_json_text(&dir.path(&name), &PartFile::Sweep(part).to_json())?;
            println!(
                "wrote {} ({} of {} evaluations); combine all parts with `pamkit design merge`",
                dir.final_path(&name).display(),
                range.len(),
                jobs.len()
            );
            Ok(None)
        }
    }
}
/// `design merge`: the library puts the parts together; the study then writes its outputs as
/// if it had run everything itself.
fn merge(setup: &StudySetup, m: &MergeArgs) -> Result<()> {
    let parts = m
        .parts
        .iter()
        .map(|p| Ok((p.display().to_string(), PartFile::read(p)?)))
        .collect::<Result<Vec<_>>>()?;
    match merge_parts(parts)? {
        Merged::Sweep(sweep) => {
            let a = StudyArgs {
                points: sweep.points,
                shard: None,
                out: m.out.clone(),
            };
            let src = Source::Merged(sweep.evaluations);
            match sweep.study.as_str() {
                "stiffness" => stiffness(setup, &a, src),
                "timing" => timing(setup, &a, src),
                "pulley" => pulley(setup, &a, src),
                other => Err(anyhow!(
                    "part files name the study {other:?}: expected stiffness, timing or pulley"
                )),
            }
        }
        Merged::Swarm(mut swarm) => {
            swarm.rescore(setup)?;
            let a = PsoArgs {
                particles: swarm.particles,
                iterations: swarm.iterations,
                seed: swarm.seed,
                out: m.out.clone(),
                checkpoint: None,
                resume: None,
                restarts: swarm.restarts,
                shard: None,
                merged: Some(swarm.best),
            };
            match swarm.study.as_str() {
                "cam" => cam(setup, &a),
                _ => combined(setup, &a),
            }
        }
    }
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

/// Write a study's CSV, plot and summary, commit the folder, and show the findings.
fn finish(dir: OutDir, name: &str, csv: String, svg: String, summary: Value) -> Result<()> {
    write_csv_text(&dir.path(format!("{name}.csv")), &csv)?;
    write_atomic(&dir.path(format!("{name}.svg")), svg.as_bytes())?;
    write_json(&dir.path("summary.json"), &summary)?;
    let shown_dir = dir.target().to_path_buf();
    dir.commit()?;
    let shown = if summary["findings"].as_array().is_some_and(|f| !f.is_empty()) {
        &summary["findings"]
    } else {
        &summary["best"]
    };
    println!("{}", serde_json::to_string_pretty(shown)?);
    println!("wrote {0}/{name}.csv, {name}.svg and summary.json", shown_dir.display());
    Ok(())
}

fn stiffness(setup: &StudySetup, a: &StudyArgs, src: Source) -> Result<()> {
    let dir = out_dir(&a.out, "stiffness")?;
    let jobs = StiffnessStudy::jobs(setup, a.points)?;
    let Some(evals) = run_jobs("stiffness", a, &jobs, src, &dir)? else {
        return dir.commit();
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
        dir,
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
        return dir.commit();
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
    finish(dir, "timing", csv, plot.to_svg(), summary)
}

fn pulley(setup: &StudySetup, a: &StudyArgs, src: Source) -> Result<()> {
    let dir = out_dir(&a.out, "pulley")?;
    let jobs = PulleyStudy::jobs(setup, a.points)?;
    let Some(evals) = run_jobs("pulley", a, &jobs, src, &dir)? else {
        return dir.commit();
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
        dir,
        "pulley",
        evaluation_csv(&jobs.problems[0], &jobs.jobs, &st.evals),
        plot.to_svg(),
        summary,
    )
}

fn cam(setup: &StudySetup, a: &PsoArgs) -> Result<()> {
    let dir = out_dir(&a.out, "cam")?;
    let p = CamStudy::problem(setup)?;
    let Some(outcome) = swarm(&p, a, "cam PSO", "cam", &dir)? else {
        return dir.commit();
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
        dir,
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
/// the restarts (then `None` after writing a part file into `dir`). A merged outcome short-cuts all that.
fn swarm(p: &DesignProblem, a: &PsoArgs, what: &str, study: &str, dir: &OutDir) -> Result<Option<SwarmOutcome>> {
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
        Some(shard) => shard.range(restarts).map_err(|e| anyhow!("--shard: {e}"))?,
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
    if let Some(shard) = shard {
        let name = shard.file_name(study, "swarm-part");
        let part = SwarmPart::new(
            study,
            (a.particles, a.iterations, a.seed),
            restarts,
            shard,
            range.clone(),
            &runs,
        );
        write_json_text(&dir.path(&name), &PartFile::Swarm(part).to_json())?;
        println!(
            "wrote {} (restarts {}..{} of {restarts}); combine all parts with `pamkit design merge`",
            dir.final_path(&name).display(),
            range.start,
            range.end
        );
        return Ok(None);
    }
    best_of_restarts(runs).map(Some).ok_or_else(|| anyhow!("no swarm ran"))
}

/// One swarm of the library's runner with a progress bar, checkpoints and Ctrl-C (which stops
/// after the current iteration; the outcome is then the best design so far). The checkpoint
/// is written straight to its path (atomically), not staged: an interrupted run must leave it
/// for `--resume`.
fn swarm_once(
    p: &DesignProblem,
    settings: &PsoSettings,
    checkpoint: Option<&Path>,
    resume: Option<&Path>,
    what: &str,
    study: &str,
) -> Result<SwarmOutcome> {
    crate::output::stop_on_ctrl_c();
    if let Some(path) = checkpoint {
        ensure_writable_file("--checkpoint", path)?;
    }
    let start = resume
        .map(|path| load_checkpoint(path, study, settings))
        .transpose()
        .map_err(|e| anyhow!("--resume: {e}"))?;
    let pb = bar((settings.particles * settings.iterations) as u64, what);
    let mut checkpoint_error = None;
    let outcome = run_swarm(p, settings, start, |st| {
        pb.set_position(st.evaluations as u64);
        if let Some(path) = checkpoint
            && let Err(e) = write_json_text(path, &checkpoint_json(study, settings, st))
        {
            checkpoint_error = Some(e);
            return false;
        }
        !crate::output::stop_requested()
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
    finish(dir, "muscle_length", csv, plot.to_svg(), summary)
}

fn combined(setup: &StudySetup, a: &PsoArgs) -> Result<()> {
    let dir = out_dir(&a.out, "combined")?;
    let p = CombinedStudy::problem(setup)?;
    let Some(outcome) = swarm(&p, a, "combined PSO", "combined", &dir)? else {
        return dir.commit();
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
        dir,
        "combined",
        history_csv("iteration,best_jump_height_m", history),
        plot.to_svg(),
        summary,
    )
}

/// The general swarm: a study file names the variables, bounds, objective and constraints.
fn pso_file(setup: &StudySetup, a: &PsoFileArgs) -> Result<()> {
    let (file, setup) = StudyFile::read_with_setup(&a.study, setup)?;
    let (study, settings, objective) = (&file.name, &file.settings, file.objective);
    let dir = out_dir(&a.out, study)?;
    let p = file.problem(&setup)?;
    let SwarmOutcome {
        best,
        eval,
        history,
        evaluations,
        stopped_early,
    } = swarm_once(
        &p,
        settings,
        a.checkpoint.as_deref(),
        a.resume.as_deref(),
        &format!("{study} PSO"),
        study,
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
    finish(dir, study, csv, plot.to_svg(), summary)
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
    write_atomic(&dir.path("knee_exo_by_angle.svg"), by_angle.to_svg().as_bytes())?;
    finish(dir, "knee_exo", csv, by_length.to_svg(), summary)
}
