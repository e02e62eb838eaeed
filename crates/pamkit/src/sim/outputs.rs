//! The simulation's output formats, for any front end: the trajectory CSV (units in the
//! column names) and `summary.json` of a jump.

use super::{ContactEventKind, Friction, IntegratorChoice, JumpResult, LOADED_FRACTION, Observation, PreparedJump};
use crate::model::Robot;
use serde_json::json;
use std::fmt::Write as _;

/// Contact-phase name of a held-contact mask.
pub fn contact_phase(robot: &Robot, held: u32) -> &'static str {
    let names: Vec<&str> = robot
        .model
        .contacts
        .iter()
        .enumerate()
        .filter(|(c, _)| held & (1 << c) != 0)
        .map(|(_, k)| k.name.as_str())
        .collect();
    match names.len() {
        0 => "flight",
        n if n == robot.model.contacts.len() && n > 1 => "double_support",
        _ if names.iter().all(|n| n.ends_with("_l")) => "left_support",
        _ if names.iter().all(|n| n.ends_with("_r")) => "right_support",
        _ => "partial_support",
    }
}

/// The contact phases of a run in time order: name (as [`contact_phase`]), start and end, s.
/// Feet on the ground change with liftoffs and touchdowns (a sliding foot is still down);
/// events at one instant make one switch.
pub fn contact_phases(robot: &Robot, job: &PreparedJump, res: &JumpResult) -> Vec<(&'static str, f64, f64)> {
    let mut phases = Vec::new();
    let (mut held, mut since) = (job.start_held, 0.0);
    let mut k = 0;
    while k < res.events.len() {
        let t = res.events[k].time;
        let mut next = held;
        while k < res.events.len() && res.events[k].time == t {
            let bit = 1u32 << res.events[k].contact;
            match res.events[k].kind {
                ContactEventKind::Liftoff => next &= !bit,
                ContactEventKind::Touchdown => next |= bit,
                ContactEventKind::SlipStart | ContactEventKind::Stick => {}
            }
            k += 1;
        }
        if next != held {
            if t > since {
                phases.push((contact_phase(robot, held), since, t));
            }
            (held, since) = (next, t);
        }
    }
    phases.push((contact_phase(robot, held), since, res.end_time));
    phases
}

/// The trajectory CSV of `simulate`: one row per observation, SI except where the column
/// name says (kPa gauge, cm, mm, cm³), then each contact's position, slip velocity and mode.
pub fn trajectory_csv(robot: &Robot, obs: &[Observation]) -> String {
    let h = trajectory_columns(robot);
    let mut s = h.join(",");
    s.push('\n');
    let mut row = Vec::with_capacity(h.len());
    for o in obs {
        trajectory_cells(robot, o, &mut row);
        for (i, cell) in row.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            let _ = match cell {
                Cell::Number(x) => write!(s, "{x}"),
                Cell::Text(t) => write!(s, "{t}"),
            };
        }
        s.push('\n');
    }
    s
}

/// One cell of the trajectory table: a number, or a name (contact phase, contact mode).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell {
    /// A number in the column's unit.
    Number(f64),
    /// A name.
    Text(&'static str),
}

/// A column of the trajectory table.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// A numeric column, in the unit its name says.
    Numbers(Vec<f64>),
    /// A column of names.
    Names(Vec<&'static str>),
}

/// The trajectory as columns, named and ordered as [`trajectory_csv`]'s (the same values).
pub fn trajectory_table(robot: &Robot, obs: &[Observation]) -> Vec<(String, Column)> {
    let names = trajectory_columns(robot);
    let mut row = Vec::with_capacity(names.len());
    let mut cols: Vec<Column> = Vec::with_capacity(names.len());
    for (k, o) in obs.iter().enumerate() {
        trajectory_cells(robot, o, &mut row);
        if k == 0 {
            cols = row
                .iter()
                .map(|c| match c {
                    Cell::Number(_) => Column::Numbers(Vec::with_capacity(obs.len())),
                    Cell::Text(_) => Column::Names(Vec::with_capacity(obs.len())),
                })
                .collect();
        }
        for (col, cell) in cols.iter_mut().zip(&row) {
            match (col, *cell) {
                (Column::Numbers(v), Cell::Number(x)) => v.push(x),
                (Column::Names(v), Cell::Text(t)) => v.push(t),
                (Column::Numbers(v), Cell::Text(_)) => v.push(f64::NAN),
                (Column::Names(v), Cell::Number(_)) => v.push(""),
            }
        }
    }
    if obs.is_empty() {
        return Vec::new();
    }
    names.into_iter().zip(cols).collect()
}

/// The trajectory CSV's column names, with their units.
pub fn trajectory_columns(robot: &Robot) -> Vec<String> {
    let m = &robot.model;
    let mut h: Vec<String> = vec!["time_s".into(), "contact_phase".into()];
    for j in m.q_names() {
        for s in ["angle_rad", "rate_rad_s", "acceleration_rad_s2", "torque_N_m"] {
            h.push(format!("{j}_{s}"));
        }
    }
    for a in &robot.actuation.actuators {
        for s in [
            "pressure_kPa",
            "air_mass_kg",
            "volume_cm3",
            "contraction_cm",
            "force_N",
            "mass_flow_kg_s",
            "tendon_stretch_mm",
            "moment_arm_cm",
        ] {
            h.push(format!("{}_{s}", a.name));
        }
    }
    let root = &m.links[0].name;
    h.extend(["tank_pressure_kPa".into(), "tank_air_mass_kg".into()]);
    for s in [
        "x_m",
        "y_m",
        "z_m",
        "roll_rad",
        "pitch_rad",
        "yaw_rad",
        "wx_rad_s",
        "wy_rad_s",
        "wz_rad_s",
        "vx_m_s",
        "vy_m_s",
        "vz_m_s",
    ] {
        h.push(format!("{root}_{s}"));
    }
    for s in [
        "com_x_m",
        "com_y_m",
        "com_z_m",
        "com_vx_m_s",
        "com_vy_m_s",
        "com_vz_m_s",
    ] {
        h.push(s.into());
    }
    for c in &m.contacts {
        h.push(format!("{}_normal_force_N", c.name));
        h.push(format!("{}_tangential_force_N", c.name));
    }
    h.push("com_power_W".into());
    for c in &m.contacts {
        for s in ["x_m", "y_m", "slip_vx_m_s", "slip_vy_m_s", "mode"] {
            h.push(format!("{}_{s}", c.name));
        }
    }
    h
}

/// One observation's cells, in the order of [`trajectory_columns`], into `row` (cleared first).
fn trajectory_cells(robot: &Robot, o: &Observation, row: &mut Vec<Cell>) {
    row.clear();
    row.push(Cell::Number(o.time));
    row.push(Cell::Text(contact_phase(robot, o.held)));
    let mut num = |x: f64| row.push(Cell::Number(x));
    for j in &o.joints {
        j.iter().for_each(|&x| num(x));
    }
    for mu in &o.muscles {
        [
            mu.pressure_gauge * 1e-3,
            mu.air_mass,
            mu.volume * 1e6,
            mu.contraction * 1e2,
            mu.force,
            mu.mass_flow,
            mu.tendon_stretch * 1e3,
            mu.moment_arm * 1e2,
        ]
        .into_iter()
        .for_each(&mut num);
    }
    [o.tank.0 * 1e-3, o.tank.1].into_iter().for_each(&mut num);
    o.root_position.iter().for_each(|&x| num(x));
    o.root_rpy.iter().for_each(|&x| num(x));
    o.root_twist.into_iter().for_each(&mut num);
    o.com.0.iter().for_each(|&x| num(x));
    o.com.1.iter().for_each(|&x| num(x));
    for f in &o.contact_force {
        num(f.z);
        num(f.x);
    }
    num(o.com_power);
    for ((p, v), mode) in o.contact_position.iter().zip(&o.contact_velocity).zip(&o.modes) {
        // The slip velocity is the contact point's horizontal velocity while on the ground.
        let (vx, vy) = if mode.on_ground() { (v.x, v.y) } else { (0.0, 0.0) };
        row.extend([p.x, p.y, vx, vy].map(Cell::Number));
        row.push(Cell::Text(mode.name()));
    }
}

/// `summary.json` of a simulated jump: events, heights, air, peaks per muscle, the feet's
/// friction report and the integrator's statistics; `seconds` is the wall time.
pub fn summary_json(
    robot: &Robot,
    job: &PreparedJump,
    res: &JumpResult,
    seconds: f64,
    warnings: &[String],
) -> serde_json::Value {
    let muscles: Vec<_> = robot
        .actuation
        .actuators
        .iter()
        .zip(&res.peaks)
        .map(|(a, p)| {
            json!({"name": a.name, "joint": a.joint, "peak_pressure_kPa": p.pressure_gauge * 1e-3, "peak_force_N": p.force,
                   "peak_torque_N_m": p.torque, "peak_contraction_cm": p.contraction * 1e2,
                   "valve_events": a.valve.events().iter().map(|e| json!({"time_s": e.time, "action": e.action.name()})).collect::<Vec<_>>()})
        })
        .collect();
    let of_kind = |kind: ContactEventKind| -> Vec<serde_json::Value> {
        res.events
            .iter()
            .filter(|e| e.kind == kind)
            .map(|e| json!({"contact": robot.model.contacts[e.contact].name, "time_s": e.time}))
            .collect()
    };
    let liftoff = of_kind(ContactEventKind::Liftoff);
    let mu = job.scenario.friction.check_coefficient();
    let feet = feet_json(robot, res, mu);
    let (phases, impacts, landing) = contact_history_json(robot, job, res);
    let (contact_model, coefficient) = match job.scenario.friction {
        Friction::Coulomb(mu) => ("coulomb", Some(mu)),
        Friction::Pinned => ("pinned", None),
    };
    let (integrator, setting) = match job.scenario.integrator {
        IntegratorChoice::Rk4 { step } => ("rk4", json!({"step_s": step})),
        IntegratorChoice::Dopri5 { rtol, max_step } => ("dopri5", json!({"rtol": rtol, "max_step_s": max_step})),
    };
    json!({
        "robot": robot.model.name,
        "warnings": warnings,
        "end": res.end.name(),
        "end_time_s": res.end_time,
        "lifted_off": !liftoff.is_empty(),
        "liftoff": liftoff,
        "touchdown": of_kind(ContactEventKind::Touchdown),
        "slip_start": of_kind(ContactEventKind::SlipStart),
        "stick": of_kind(ContactEventKind::Stick),
        "phases": phases,
        "impacts": impacts,
        "landing": landing,
        "flights": res.flights.iter().map(|f| json!({"liftoff_s": f.liftoff, "apex_s": f.apex_time, "jump_height_m": f.apex_height,
            "touchdown_s": f.touchdown, "torso_travel_at_touchdown_m": f.travel})).collect::<Vec<_>>(),
        "apex_time_s": res.apex_time,
        "jump_height_m": res.jump_height,
        "jump_height_definition": "highest torso height minus the standing torso height (thesis ch. 5)",
        "standing_height_m": robot.standing_height,
        "max_torso_height_m": res.max_root_height,
        "com_rise_m": res.com_rise,
        "source_pressure_kPa": (robot.actuation.source_pressure - robot.actuation.gas.atmosphere) * 1e-3,
        "air_used_kg": res.air_used,
        "air_mass_start_end_kg": [res.air_mass.0, res.air_mass.1],
        "muscles": muscles,
        "contact_model": contact_model,
        "friction_coefficient": coefficient,
        "friction_demand_rule": format!("largest |tangential|/normal force of a stuck foot while its normal force exceeds {} % of the robot's weight; a foot slips if it slides while loaded or its demand exceeds μ ({mu})", LOADED_FRACTION * 100.0),
        "feet": feet,
        "integrator": {"method": integrator, "settings": setting, "steps": res.stats.steps, "rejected_steps": res.stats.rejected,
                       "evaluations": res.stats.evaluations, "event_iterations": res.stats.event_iterations,
                       "min_step_s": res.stats.min_step, "max_step_s": res.stats.max_step, "wall_time_s": seconds,
                       "max_contact_drift_m": res.max_contact_drift},
    })
}

/// `summary.json`'s `feet`: each foot's friction demand and slip, and whether it slips
/// against `mu` by [`super::FootReport::slips`].
fn feet_json(robot: &Robot, res: &JumpResult, mu: f64) -> serde_json::Value {
    let feet: Vec<_> = robot
        .model
        .contacts
        .iter()
        .zip(&res.feet)
        .map(|(c, f)| {
            json!({"contact": c.name, "friction_demand": f.friction_demand, "friction_demand_time_s": f.friction_demand_time,
                   "slip_distance_m": f.slip_distance, "slip_time_s": f.slip_time, "loaded_slip_time_s": f.loaded_slip_time,
                   "slips": f.slips(mu)})
        })
        .collect();
    json!(feet)
}

/// `summary.json`'s `phases`, `impacts` (every touchdown) and `landing` (how a run that came
/// down after a flight ended; null otherwise).
fn contact_history_json(
    robot: &Robot,
    job: &PreparedJump,
    res: &JumpResult,
) -> (serde_json::Value, serde_json::Value, serde_json::Value) {
    let phases: Vec<_> = contact_phases(robot, job, res)
        .into_iter()
        .map(|(name, start, end)| json!({"phase": name, "start_s": start, "end_s": end}))
        .collect();
    let impacts: Vec<_> = res
        .impacts
        .iter()
        .map(|i| {
            json!({"contact": robot.model.contacts[i.contact].name, "time_s": i.time, "normal_impulse_N_s": i.normal_impulse,
                   "tangential_impulse_N_s": i.tangential_impulse, "energy_lost_J": i.energy_lost, "sliding": i.sliding,
                   "after_flight": i.after_flight})
        })
        .collect();
    let landing = res.landing().map(|o| {
        json!({"outcome": o.name(), "peak_normal_force_N": res.peak_landing_force,
               "end_torso_tilt_deg": res.end_tilt.to_degrees(), "end_torso_height_m": res.end_root_height})
    });
    (json!(phases), json!(impacts), json!(landing))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotWorkspace;
    use crate::sim::{Scenario, SimWorkspace, observe, prepare, simulate};

    #[test]
    fn a_landing_run_has_its_stance_flight_and_landing_phases_back_to_back() {
        let robot = Robot::jumping_robot().unwrap();
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        let mut sc = Scenario::default_jump(&joints);
        let window = crate::pneumatics::ValveSchedule::window(0.0, 0.067).unwrap();
        sc.valves.iter_mut().for_each(|(_, v)| *v = window.clone());
        sc.end = crate::sim::EndCondition::Rest;
        sc.time_limit = 1.5;
        let job = prepare(&robot, &sc).unwrap();
        let res = simulate(&job, &mut SimWorkspace::new(&job.robot), false).unwrap();
        let phases = contact_phases(&robot, &job, &res);
        let names: Vec<&str> = phases.iter().map(|p| p.0).collect();
        assert_eq!(names, ["double_support", "flight", "double_support"], "{phases:?}");
        assert_eq!(phases[0].1, 0.0);
        assert_eq!(phases[1].1, res.liftoff_time().unwrap());
        assert_eq!(phases[2].1, res.impacts[0].time);
        assert_eq!(phases.last().unwrap().2, res.end_time);
        for w in phases.windows(2) {
            assert_eq!(w[0].2, w[1].1, "back to back: {phases:?}");
        }
        let summary = summary_json(&robot, &job, &res, 0.0, &[]);
        assert_eq!(summary["phases"].as_array().unwrap().len(), 3);
        assert_eq!(summary["phases"][1]["phase"], "flight");
        assert_eq!(summary["landing"]["outcome"], "fallen");
        assert_eq!(summary["impacts"].as_array().unwrap().len(), 2);
    }

    fn jump() -> (PreparedJump, JumpResult, Vec<Observation>) {
        let robot = Robot::jumping_robot().unwrap();
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        let job = prepare(&robot, &Scenario::default_jump(&joints)).unwrap();
        let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
        let mut rw = RobotWorkspace::new(&job.robot);
        let obs = res
            .samples
            .iter()
            .map(|s| observe(&job.robot, &mut rw, s, &job.scenario).unwrap())
            .collect();
        (job, res, obs)
    }

    #[test]
    fn every_row_has_a_value_per_column_and_the_numbers_are_the_observations() {
        let (job, _, obs) = jump();
        let csv = trajectory_csv(&job.robot, &obs);
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (t, p, z) = (col("time_s"), col("knee_r_pressure_kPa"), col("tank_pressure_kPa"));
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), obs.len());
        for (r, o) in rows.iter().zip(&obs) {
            assert_eq!(r.len(), header.len());
            assert_eq!(r[t].parse::<f64>().unwrap(), o.time);
            assert_eq!(r[z].parse::<f64>().unwrap(), o.tank.0 * 1e-3, "kPa gauge");
            let knee = job
                .robot
                .actuation
                .actuators
                .iter()
                .position(|a| a.name == "knee_r")
                .unwrap();
            assert_eq!(r[p].parse::<f64>().unwrap(), o.muscles[knee].pressure_gauge * 1e-3);
        }
        assert_eq!(rows[0][col("contact_phase")], "double_support");
        assert_eq!(rows.last().unwrap()[col("contact_phase")], "flight");
    }

    #[test]
    fn the_table_holds_the_csv_values_column_by_column() {
        let (job, _, obs) = jump();
        let csv = trajectory_csv(&job.robot, &obs);
        let table = trajectory_table(&job.robot, &obs);
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let names: Vec<&str> = table.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(header, names);
        for (r, line) in lines.enumerate() {
            for ((name, col), cell) in table.iter().zip(line.split(',')) {
                match col {
                    Column::Numbers(v) => assert_eq!(v[r], cell.parse::<f64>().unwrap(), "{name} row {r}"),
                    Column::Names(v) => assert_eq!(v[r], cell, "{name} row {r}"),
                }
            }
        }
        assert!(
            matches!(table[1].1, Column::Names(_)),
            "contact_phase is a column of names"
        );
        assert!(trajectory_table(&job.robot, &[]).is_empty());
    }

    #[test]
    fn the_summary_reports_the_result() {
        let (job, res, _) = jump();
        let s = summary_json(&job.robot, &job, &res, 0.5, &["a warning".to_string()]);
        assert_eq!(s["warnings"][0], "a warning");
        assert_eq!(s["jump_height_m"], res.jump_height);
        assert_eq!(s["air_used_kg"], res.air_used);
        assert_eq!(s["lifted_off"], true);
        assert_eq!(
            s["muscles"].as_array().unwrap().len(),
            job.robot.actuation.actuators.len()
        );
        assert_eq!(s["integrator"]["wall_time_s"], 0.5);
        assert_eq!(s["contact_model"], "coulomb");
    }
}
