//! The output files of one simulated jump, as `pamkit simulate` writes them and the Python
//! API's `Result.write(dir)` does: the trajectory CSV, the summary JSON, the SVG figures and the
//! self-contained animation page. Building them is here, once; writing them (staged, atomic) is
//! each front end's job.

#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

use pamkit::model::{Robot, RobotWorkspace};
use pamkit::sim::outputs::{contact_phase, summary_json, trajectory_csv};
use pamkit::sim::{ContactEventKind, JumpResult, Observation, PreparedJump, observe};
use pamkit_report::{Animation, AnimationFrame, LinePlot, LineStyle, Series, animation_html};

/// What kind of file an output is, so a front end can check it before writing (no NaN in CSV
/// or JSON).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// Comma-separated table.
    Csv,
    /// JSON document.
    Json,
    /// SVG figure.
    Svg,
    /// HTML page.
    Html,
}

/// One output file: its name in the output folder, its kind and its text.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputFile {
    /// File name, e.g. `trajectory.csv`.
    pub name: &'static str,
    /// Its kind.
    pub kind: FileKind,
    /// Its contents.
    pub text: String,
}

/// The observations of a run's recorded samples (what the CSV and figures show).
pub fn observations(job: &PreparedJump, res: &JumpResult) -> Result<Vec<Observation>, String> {
    let mut rw = RobotWorkspace::new(&job.robot);
    res.samples
        .iter()
        .map(|s| observe(&job.robot, &mut rw, s, &job.scenario).map_err(|e| e.to_string()))
        .collect()
}

/// Every output file of a simulated jump, in the order `pamkit simulate` writes them:
/// `trajectory.csv`, the figures (`*.svg`), `animation.html` and `summary.json` (`seconds` is the
/// wall time it reports; `warnings` are listed in it).
pub fn jump_files(
    job: &PreparedJump,
    res: &JumpResult,
    obs: &[Observation],
    seconds: f64,
    warnings: &[String],
) -> Vec<OutputFile> {
    let robot = &job.robot;
    let mut files = vec![OutputFile {
        name: "trajectory.csv",
        kind: FileKind::Csv,
        text: trajectory_csv(robot, obs),
    }];
    files.extend(jump_plots(robot, res, obs).into_iter().map(|(name, text)| OutputFile {
        name,
        kind: FileKind::Svg,
        text,
    }));
    files.push(OutputFile {
        name: "animation.html",
        kind: FileKind::Html,
        text: animation_html(&jump_animation(robot, res, obs)),
    });
    files.push(OutputFile {
        name: "summary.json",
        kind: FileKind::Json,
        text: format!("{:#}\n", summary_json(robot, job, res, seconds, warnings)),
    });
    files
}

/// `p` with a vertical line at each liftoff and touchdown (once per instant) and at the top of
/// each flight, in ms.
fn with_events(mut p: LinePlot, res: &JumpResult) -> LinePlot {
    let mut seen: Vec<(f64, ContactEventKind)> = Vec::new();
    for e in &res.events {
        let marked = matches!(e.kind, ContactEventKind::Liftoff | ContactEventKind::Touchdown);
        if marked && !seen.iter().any(|&(t, k)| k == e.kind && (t - e.time).abs() < 1e-6) {
            seen.push((e.time, e.kind));
            p = p.vline(e.time * 1e3, e.kind.name());
        }
    }
    for t in apex_times(res) {
        p = p.vline(t * 1e3, "apex");
    }
    p
}

/// The top of every flight (s), with the located apex of a run that stopped there.
fn apex_times(res: &JumpResult) -> Vec<f64> {
    let mut times: Vec<f64> = res.flights.iter().map(|f| f.apex_time).collect();
    if let Some(t) = res.apex_time
        && !times.iter().any(|&x| (x - t).abs() < 1e-6)
    {
        times.push(t);
    }
    times
}

/// The SVG figures of a jump, named as `pamkit simulate` writes them (thesis Figs. 5.7–5.8 and
/// 6.8–6.9 in style): pressures, joint angles, torso height, muscle contraction, volume, force
/// and centre-of-mass power, each with the liftoffs, touchdowns and apex marked.
pub fn jump_plots(robot: &Robot, res: &JumpResult, obs: &[Observation]) -> Vec<(&'static str, String)> {
    let t: Vec<f64> = obs.iter().map(|o| o.time * 1e3).collect();
    let per_muscle = |title: &str, y: &str, f: &dyn Fn(&pamkit::sim::MuscleObservation) -> f64| {
        let mut p = LinePlot::new(title, "time (ms)", y);
        for (i, a) in robot.actuation.actuators.iter().enumerate() {
            let style = if a.name.ends_with("_l") {
                LineStyle::Dashed
            } else {
                LineStyle::Solid
            };
            p = p.series(
                Series::from_xy(&a.name, &t, &obs.iter().map(|o| f(&o.muscles[i])).collect::<Vec<_>>()).style(style),
            );
        }
        with_events(p, res)
    };
    let pressures = per_muscle("Muscle pressures", "pressure (kPa gauge)", &|m| m.pressure_gauge * 1e-3).series(
        Series::from_xy(
            "source tank",
            &t,
            &obs.iter().map(|o| o.tank.0 * 1e-3).collect::<Vec<_>>(),
        )
        .style(LineStyle::Dotted),
    );
    let mut angles = LinePlot::new("Joint angles", "time (ms)", "angle (deg)");
    for (k, name) in robot.model.q_names().iter().enumerate() {
        let style = if name.ends_with("_l") {
            LineStyle::Dashed
        } else {
            LineStyle::Solid
        };
        angles = angles.series(
            Series::from_xy(
                name,
                &t,
                &obs.iter().map(|o| o.joints[k][0].to_degrees()).collect::<Vec<_>>(),
            )
            .style(style),
        );
    }
    let root = &robot.model.links[0].name;
    let torso = with_events(
        LinePlot::new("Torso and centre-of-mass height", "time (ms)", "height (m)")
            .series(Series::from_xy(
                &format!("{root} height"),
                &t,
                &obs.iter().map(|o| o.root_position.z).collect::<Vec<_>>(),
            ))
            .series(
                Series::from_xy("centre of mass", &t, &obs.iter().map(|o| o.com.0.z).collect::<Vec<_>>())
                    .style(LineStyle::Dashed),
            )
            .series(
                Series::from_xy(
                    "standing height",
                    &[t[0], *t.last().unwrap_or(&0.0)],
                    &[robot.standing_height; 2],
                )
                .style(LineStyle::Dotted),
            ),
        res,
    );
    let power = with_events(
        LinePlot::new("Centre-of-mass power", "time (ms)", "power (W)").series(Series::from_xy(
            "m a·v of the centre of mass",
            &t,
            &obs.iter().map(|o| o.com_power).collect::<Vec<_>>(),
        )),
        res,
    );
    let plots = [
        ("pressures.svg", with_events(pressures, res)),
        ("joint_angles.svg", with_events(angles, res)),
        ("torso_height.svg", torso),
        (
            "muscle_contraction.svg",
            per_muscle("Muscle contraction", "contraction (cm)", &|m| m.contraction * 1e2),
        ),
        (
            "muscle_volume.svg",
            per_muscle("Muscle air volume", "volume (cm³)", &|m| m.volume * 1e6),
        ),
        (
            "muscle_force.svg",
            per_muscle("Muscle force", "force (N)", &|m| m.force),
        ),
        ("com_power.svg", power),
    ];
    plots.into_iter().map(|(name, p)| (name, p.to_svg())).collect()
}

/// The animation of a jump: the stick figure of every observation, its contact phase, and the
/// contact events and apex as labelled moments.
pub fn jump_animation(robot: &Robot, res: &JumpResult, obs: &[Observation]) -> Animation {
    let mut events: Vec<(f64, String)> = Vec::new();
    for e in &res.events {
        let label = e.kind.name();
        if !events.iter().any(|(t, l)| (t - e.time).abs() < 1e-6 && l == label) {
            events.push((e.time, label.to_string()));
        }
    }
    for t in apex_times(res) {
        events.push((t, "apex".into()));
    }
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    Animation {
        title: format!("{} — jump height {:.3} m", robot.model.name, res.jump_height),
        link_names: robot.model.links.iter().map(|l| l.name.clone()).collect(),
        frames: obs
            .iter()
            .map(|o| AnimationFrame {
                time: o.time,
                segments: o.segments.iter().map(|[a, b]| [(a.x, a.z), (b.x, b.z)]).collect(),
                torso_height: o.root_position.z,
                phase: contact_phase(robot, o.held).to_string(),
            })
            .collect(),
        events,
        standing_height: robot.standing_height,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pamkit::description::scenario::{parse_scenario, resolve_valves};
    use pamkit::sim::{SimWorkspace, prepare, simulate};

    /// `models/double_hop.toml`: a short push, a vent and a second inflation, Coulomb feet.
    fn double_hop() -> (PreparedJump, JumpResult) {
        let robot = Robot::jumping_robot().unwrap();
        let names: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        let file = parse_scenario(include_str!("../../../models/double_hop.toml"), "double_hop.toml").unwrap();
        let mut sc = file.scenario;
        sc.valves = resolve_valves(&file.valves, &names).unwrap();
        let job = prepare(&robot, &sc).unwrap();
        let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
        (job, res)
    }

    #[test]
    fn every_flight_has_its_apex_marked_in_the_figures_and_the_animation_in_time_order() {
        let (job, res) = double_hop();
        assert_eq!(res.flights.len(), 2);
        assert_eq!(res.apex_time, None, "a run to the time limit has no located apex");
        let obs = observations(&job, &res).unwrap();
        let plots = jump_plots(&job.robot, &res, &obs);
        let (_, torso) = plots.iter().find(|(n, _)| *n == "torso_height.svg").unwrap();
        assert_eq!(torso.matches(">apex<").count(), 2, "one apex line per flight");
        let anim = jump_animation(&job.robot, &res, &obs);
        let apexes: Vec<f64> = anim
            .events
            .iter()
            .filter(|(_, l)| l == "apex")
            .map(|(t, _)| *t)
            .collect();
        assert_eq!(apexes, [res.flights[0].apex_time, res.flights[1].apex_time]);
        assert!(anim.events.windows(2).all(|w| w[0].0 <= w[1].0), "{:?}", anim.events);
    }
}
