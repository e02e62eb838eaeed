//! Fuzz tests of the TOML loaders: the scenario file (with its schedule writer and, for small
//! runs, the simulation), the actuation file, the study file, the arm file, the calibration
//! file and the fitted-muscle export into an actuation file. Each loader gets structure-aware
//! edits of its built-in file and raw edits; see `fuzz_common` for the cases and properties.

mod fuzz_common;

use fuzz_common::*;
use pamkit::calib::arm::Arm2Dof;
use pamkit::calib::arm_file::ARM_2DOF_TOML;
use pamkit::calib::calibration::parse_calibration;
use pamkit::calib::export::{MuscleExport, actuation_with_muscle};
use pamkit::calib::polynomial::{Polynomial1, Polynomial2};
use pamkit::description::actuation::{JUMPING_ROBOT_ACTUATION, parse_actuation};
use pamkit::description::scenario::{DEFAULT_SCENARIO, FileRef, parse_scenario, resolve_valves, schedule_toml};
use pamkit::design::StudySetup;
use pamkit::design::studies::study_file::StudyFile;
use pamkit::model::Robot;
use pamkit::robots::jumping;
use pamkit::sim::{IntegratorChoice, Scenario, SimWorkspace, prepare, simulate};

use std::sync::OnceLock;

const EXAMPLE_STUDY: &str = include_str!("../../../models/example_study.toml");

/// A calibration file as `pamkit calib fit-sensor` writes it (four muscles of the arm).
const CALIBRATION: &str = r#"
[[muscle]]
name = "m1"
data = "muscle1_blocked_force.csv"
contraction_m = [[0, 0, 1.25e-3], [1, 0, 1.2e-2], [1, 1, -3.3e-4]]
force_N = [[0, 0, 100.0], [0, 1, -25.5], [2, 1, 0.1]]
contraction_r_squared = 0.997
contraction_rmse = "0.4900 mm"
force_r_squared = 0.99
force_rmse = "2.8000 N"

[[muscle]]
name = "m2"
contraction_m = [[0, 0, 1e-3], [1, 0, 1e-2]]
force_N = [[0, 0, 50.0], [1, 0, 3.0]]
"#;

/// The built-in robot (built once).
fn robot() -> &'static Robot {
    static R: OnceLock<Robot> = OnceLock::new();
    R.get_or_init(|| Robot::jumping_robot().expect("the built-in robot"))
}

/// The thesis study set-up (built once).
fn setup() -> &'static StudySetup {
    static S: OnceLock<StudySetup> = OnceLock::new();
    S.get_or_init(|| StudySetup::thesis(robot()))
}

fn joints(r: &Robot) -> Vec<&str> {
    r.actuation.actuators.iter().map(|a| a.name.as_str()).collect()
}

/// Words the scenario loader knows, for structure-aware values.
const SCENARIO_WORDS: &[&str] = &[
    "builtin",
    "pinned",
    "apex",
    "landing",
    "time",
    "rk4",
    "dopri5",
    "euler",
    "inflate",
    "seal",
    "vent",
    "open",
    "close",
    "exhaust",
    "all",
    "knee",
    "hip",
    "knee_r",
    "hip_l",
    "elbow",
    "models/jumping_robot.sdf",
];
const SCENARIO_KEYS: &[&str] = &[
    "robot",
    "actuation",
    "start",
    "crouch",
    "joints",
    "source",
    "pressure",
    "valves",
    "integrator",
    "method",
    "rtol",
    "max_step",
    "step",
    "output",
    "interval",
    "end",
    "condition",
    "time_limit",
    "contact",
    "friction",
    "at",
    "action",
    "open",
    "close",
    "knee_r",
    "hip_l",
    "all",
];

/// Whether the integrator settings make a short run (so the fuzz suite stays fast).
fn small_run(s: &Scenario) -> bool {
    let steps = match s.integrator {
        IntegratorChoice::Rk4 { step } => s.time_limit / step,
        IntegratorChoice::Dopri5 { rtol, max_step } if rtol >= 1e-9 => s.time_limit / max_step,
        IntegratorChoice::Dopri5 { .. } => f64::INFINITY,
    };
    steps <= 20_000.0 && s.time_limit <= 2.0
}

const SCENARIO_NAME: &str = "fuzz/scenario.toml";

/// The scenario properties: no panic; errors name the file and an existing key; accepted
/// files hold finite values, write schedules that read back, and prepare (and, when small,
/// simulate) to finite numbers or an error.
fn check_scenario(text: &str) {
    let f = match parse_scenario(text, SCENARIO_NAME) {
        Err(e) => return check_keyed_error(text, SCENARIO_NAME, &e.key, &message(&e), "toml", 0),
        Ok(f) => f,
    };
    assert_finite("scenario", &f);
    let written = schedule_toml("fuzz", &f.valves);
    match parse_scenario(&written, "schedule.toml") {
        Ok(back) => assert_eq!(back.valves, f.valves, "written schedules read back:\n{written}"),
        Err(e) => panic!("a written schedule does not read back: {e}\n{written}"),
    }
    if f.robot != FileRef::Builtin || f.actuation != FileRef::Builtin {
        return;
    }
    let r = robot();
    let mut scenario = f.scenario.clone();
    scenario.valves = match resolve_valves(&f.valves, &joints(r)) {
        Ok(v) => v,
        Err(m) => return assert!(m.contains("valves"), "a valve error names no key: {m}"),
    };
    let Ok(job) = prepare(r, &scenario) else { return };
    assert_finite("prepared start state", &job.y0);
    if !small_run(&job.scenario) {
        return;
    }
    let mut sw = SimWorkspace::new(&job.robot);
    if let Ok(res) = simulate(&job, &mut sw, false) {
        let summary = (
            res.end_time,
            res.apex_time,
            res.max_root_height,
            res.jump_height,
            res.com_rise,
            res.peak_com_power,
            &res.peaks,
            res.air_used,
            res.air_mass,
            &res.feet,
            res.max_contact_drift,
            &res.events,
        );
        assert_finite("simulation summary", &summary);
    }
}

const ACTUATION_NAME: &str = "fuzz/actuation.toml";
const ACTUATION_WORDS: &[&str] = &[
    "negative",
    "positive",
    "inward",
    "pulley",
    "cam",
    "lever",
    "gear",
    "mesh_smooth",
    "mesh_smooth_raw",
    "reference_cubic",
    "surface",
    "tube",
    "knee_r",
    "hip_r",
    "hip_l",
    "knee_l",
    "elbow",
];
const ACTUATION_KEYS: &[&str] = &[
    "gas",
    "gas_constant",
    "temperature",
    "viscosity",
    "atmosphere",
    "source",
    "volume",
    "pressure",
    "tube",
    "length",
    "inner_diameter",
    "roughness",
    "valves",
    "sigmoid_time_constant",
    "muscle",
    "force_model",
    "surface_terms_cm_kPa",
    "stretch_stiffness",
    "volume_cm3",
    "volume_valid_to",
    "dead_volume",
    "length_scale",
    "defaults",
    "actuator",
    "joint",
    "drives",
    "transmission",
    "type",
    "radius",
    "r0",
    "slope",
    "link_length",
    "mounting_angle",
    "anchor_distance",
    "attach_flexion",
    "tendon_stiffness",
    "damping",
    "spring",
    "stiffness",
    "engage_angle",
    "engage",
];

/// The actuation properties: no panic; errors name the file and an existing key; accepted
/// files hold finite values, and with the built-in robot prepare a finite start state.
fn check_actuation(text: &str) {
    let a = match parse_actuation(text, ACTUATION_NAME) {
        Err(e) => return check_keyed_error(text, ACTUATION_NAME, &e.key, &message(&e), "toml", 0),
        Ok(a) => a,
    };
    assert_finite("actuation", &a);
    let Ok(model) = jumping::model() else { return };
    let Ok(r) = Robot::new(model, a) else { return };
    if let Ok(job) = prepare(&r, &Scenario::default_jump(&joints(&r))) {
        assert_finite("prepared start state", &job.y0);
    }
}

const STUDY_NAME: &str = "fuzz/study.toml";
const STUDY_WORDS: &[&str] = &[
    "jump_height",
    "com_rise",
    "liftoff_time",
    "peak_power",
    "air_used",
    "fun",
    "all",
    "hips",
    "knees",
    "knee_r",
    "elbows",
    "cam_r0",
    "cam_slope",
    "pulley_radius",
    "tendon_stiffness",
    "valve_open",
    "inflation_duration",
    "hip_offset",
    "length_scale",
    "source_pressure",
    "a/b",
];
const STUDY_KEYS: &[&str] = &[
    "name",
    "tendon_stiffness",
    "objective",
    "constraints",
    "max_pressure",
    "no_slip",
    "swarm",
    "particles",
    "iterations",
    "seed",
    "variable",
    "parameter",
    "joints",
    "min",
    "max",
    "log",
];

/// The study-file properties: no panic; errors name the file and an existing key; accepted
/// files hold finite values and make a design problem or an error.
fn check_study(text: &str) {
    let s = setup();
    let f = match StudyFile::parse(text, STUDY_NAME, s) {
        Err(e) => return check_keyed_error(text, STUDY_NAME, &e.key, &message(&e), "toml", 0),
        Ok(f) => f,
    };
    assert_finite("study file", &f);
    assert!(!f.variables.is_empty() && f.settings.particles > 0 && f.settings.iterations > 0);
}

const ARM_NAME: &str = "fuzz/arm_2dof.toml";
const ARM_WORDS: &[&str] = &["m1", "m2", "m3", "m4", " "];
const ARM_KEYS: &[&str] = &[
    "pretension",
    "nominal_contraction",
    "joint1",
    "joint2",
    "joint3",
    "link_length",
    "pulley_radius",
    "nominal_angle",
    "range",
    "muscles",
    "left",
    "right",
];

/// The arm-file properties: no panic; errors name the file and an existing key; accepted
/// files hold finite values and positive lengths.
fn check_arm(text: &str) {
    let arm = match Arm2Dof::from_toml_str(text, ARM_NAME) {
        Err(e) => return check_keyed_error(text, ARM_NAME, &e.key, &message(&e), "toml", 0),
        Ok(a) => a,
    };
    assert_finite("arm file", &arm);
    assert!(
        arm.link_lengths.iter().chain(&arm.pulley_radius).all(|&x| x > 0.0),
        "{arm:?}"
    );
}

const CALIBRATION_NAME: &str = "fuzz/calibration.toml";
const CALIBRATION_KEYS: &[&str] = &[
    "muscle",
    "name",
    "data",
    "contraction_m",
    "force_N",
    "contraction_r_squared",
    "contraction_rmse",
    "force_r_squared",
    "force_rmse",
];

/// The calibration-file properties: no panic; errors name the file and an existing key
/// (muscles and terms are counted from 1 there); accepted files hold finite coefficients.
fn check_calibration(text: &str) {
    match parse_calibration(text, CALIBRATION_NAME) {
        Err(e) => check_keyed_error(text, CALIBRATION_NAME, &e.key, &message(&e), "(file)", 1),
        Ok(c) => {
            assert_finite("calibration", &c);
            assert!(!c.is_empty());
        }
    }
}

const EXPORT_NAME: &str = "fuzz/base_actuation.toml";

/// The built-in actuation with a fitted surface muscle and volume curve written in (so the
/// `surface_terms_cm_kPa` and `volume_cm3` readers get edits too).
fn surface_actuation() -> &'static str {
    static S: OnceLock<String> = OnceLock::new();
    S.get_or_init(|| {
        let force = Polynomial2 {
            terms: vec![(0, 0, 1.0), (1, 0, -2.0e3), (0, 1, 1.0e-3), (1, 1, 0.5), (3, 0, 1e4)],
        };
        let volume = Polynomial1 {
            coefficients: vec![1e-5, 2e-4, -1e-3],
        };
        let m = MuscleExport {
            force: Some(&force),
            volume: Some((&volume, 0.05)),
            comment: String::new(),
        };
        actuation_with_muscle(JUMPING_ROBOT_ACTUATION, "built-in", &m).expect("the export loads")
    })
}

/// The export properties: writing a fitted muscle into an edited base file never panics, its
/// errors name the base file, and what it writes is an actuation file that loads.
fn check_export(text: &str) {
    let force = Polynomial2 {
        terms: vec![(0, 0, 1.0), (1, 0, -2.0e3), (0, 1, 1.0e-3), (1, 1, 0.5)],
    };
    let volume = Polynomial1 {
        coefficients: vec![1e-5, 2e-4, -1e-3],
    };
    let m = MuscleExport {
        force: Some(&force),
        volume: Some((&volume, 0.05)),
        comment: "fitted by the fuzz test\nsecond line".into(),
    };
    match actuation_with_muscle(text, EXPORT_NAME, &m) {
        Err(e) => {
            let shown = message(&e);
            assert!(shown.contains(EXPORT_NAME), "error does not name the file: {shown}");
        }
        Ok(out) => {
            if let Err(e) = parse_actuation(&out, "exported.toml") {
                panic!("the exported file does not load: {e}\n{out}");
            }
        }
    }
}

#[test]
fn the_mutation_machinery_works_on_every_built_in_file() {
    for text in [
        DEFAULT_SCENARIO,
        JUMPING_ROBOT_ACTUATION,
        EXAMPLE_STUDY,
        ARM_2DOF_TOML,
        CALIBRATION,
    ] {
        self_test_toml(text);
    }
    // The unmutated files pass their own properties, and a few hand-made bad ones fail them
    // the expected way (so the checks can fail).
    check_scenario(DEFAULT_SCENARIO);
    check_actuation(JUMPING_ROBOT_ACTUATION);
    check_actuation(surface_actuation());
    assert!(surface_actuation().contains("surface_terms_cm_kPa"));
    check_study(EXAMPLE_STUDY);
    check_arm(ARM_2DOF_TOML);
    check_calibration(CALIBRATION);
    check_export(JUMPING_ROBOT_ACTUATION);
    assert!(parse_scenario(DEFAULT_SCENARIO, SCENARIO_NAME).is_ok());
    let bad = std::panic::catch_unwind(|| check_keyed_error("[a]\nb = 1", "f", "a.c.d", "f: a.c.d: x", "toml", 0));
    assert!(bad.is_err(), "a key through a missing table is refused");
    let bad = std::panic::catch_unwind(|| check_keyed_error("[a]\nb = 1", "f", "toml", "f: toml: x", "toml", 0));
    assert!(bad.is_err(), "a syntax key for valid TOML is refused");
    let bad = std::panic::catch_unwind(|| assert_finite("x", &(1.0, f64::NAN)));
    assert!(bad.is_err(), "NaN is found");
}

#[test]
fn scenario_structured() {
    fuzz(
        "scenario_structured",
        toml_mutations(DEFAULT_SCENARIO, SCENARIO_WORDS, SCENARIO_KEYS, 4),
        0.005,
        0.05,
        |text| {
            check_scenario(text);
            let t: &str = text;
            parse_scenario(t, SCENARIO_NAME).is_ok()
        },
    );
}

#[test]
fn scenario_raw() {
    fuzz(
        "scenario_raw",
        raw_mutations(
            DEFAULT_SCENARIO,
            &[
                "[valves]",
                "[start]",
                "ms",
                "deg",
                "nan",
                "1e400",
                "rk4",
                "\"pinned\"",
                "-",
            ],
        ),
        0.005,
        0.05,
        |bytes| {
            check_scenario(&lossy(bytes));
            let t = &lossy(bytes);
            parse_scenario(t, SCENARIO_NAME).is_ok()
        },
    );
}

#[test]
fn actuation_structured() {
    fuzz(
        "actuation_structured",
        toml_mutations(JUMPING_ROBOT_ACTUATION, ACTUATION_WORDS, ACTUATION_KEYS, 4),
        0.005,
        0.05,
        |text| {
            check_actuation(text);
            let t: &str = text;
            parse_actuation(t, ACTUATION_NAME).is_ok()
        },
    );
}

#[test]
fn actuation_surface_structured() {
    fuzz(
        "actuation_surface_structured",
        toml_mutations(surface_actuation(), ACTUATION_WORDS, ACTUATION_KEYS, 3),
        0.005,
        0.05,
        |text| {
            check_actuation(text);
            let t: &str = text;
            parse_actuation(t, ACTUATION_NAME).is_ok()
        },
    );
}

#[test]
fn actuation_raw() {
    fuzz(
        "actuation_raw",
        raw_mutations(
            JUMPING_ROBOT_ACTUATION,
            &["[[actuator]]", "[muscle]", "psi", "cm", "nan", "1e400", "-", "0"],
        ),
        0.005,
        0.05,
        |bytes| {
            check_actuation(&lossy(bytes));
            let t = &lossy(bytes);
            parse_actuation(t, ACTUATION_NAME).is_ok()
        },
    );
}

#[test]
fn study_structured() {
    fuzz(
        "study_structured",
        toml_mutations(EXAMPLE_STUDY, STUDY_WORDS, STUDY_KEYS, 4),
        0.005,
        0.05,
        |text| {
            check_study(text);
            let t: &str = text;
            StudyFile::parse(t, STUDY_NAME, setup()).is_ok()
        },
    );
}

#[test]
fn study_raw() {
    fuzz(
        "study_raw",
        raw_mutations(
            EXAMPLE_STUDY,
            &["[[variable]]", "[swarm]", "kPa", "cm", "nan", "-", "0", "true"],
        ),
        0.005,
        0.05,
        |bytes| {
            check_study(&lossy(bytes));
            let t = &lossy(bytes);
            StudyFile::parse(t, STUDY_NAME, setup()).is_ok()
        },
    );
}

#[test]
fn arm_structured() {
    fuzz(
        "arm_structured",
        toml_mutations(ARM_2DOF_TOML, ARM_WORDS, ARM_KEYS, 4),
        0.005,
        0.05,
        |text| {
            check_arm(text);
            let t: &str = text;
            Arm2Dof::from_toml_str(t, ARM_NAME).is_ok()
        },
    );
}

#[test]
fn arm_raw() {
    fuzz(
        "arm_raw",
        raw_mutations(ARM_2DOF_TOML, &["[joint1]", "deg", "cm", "N", "nan", "-", "0"]),
        0.005,
        0.05,
        |bytes| {
            check_arm(&lossy(bytes));
            let t = &lossy(bytes);
            Arm2Dof::from_toml_str(t, ARM_NAME).is_ok()
        },
    );
}

#[test]
fn calibration_structured() {
    fuzz(
        "calibration_structured",
        toml_mutations(CALIBRATION, &["m1", "m2", "m3"], CALIBRATION_KEYS, 4),
        0.005,
        0.05,
        |text| {
            check_calibration(text);
            let t: &str = text;
            parse_calibration(t, CALIBRATION_NAME).is_ok()
        },
    );
}

#[test]
fn calibration_raw() {
    fuzz(
        "calibration_raw",
        raw_mutations(CALIBRATION, &["[[muscle]]", "[0, 0, 1.0]", "nan", "-", "10", "1e400"]),
        0.005,
        0.05,
        |bytes| {
            check_calibration(&lossy(bytes));
            let t = &lossy(bytes);
            parse_calibration(t, CALIBRATION_NAME).is_ok()
        },
    );
}

#[test]
fn export_structured() {
    fuzz(
        "export_structured",
        toml_mutations(JUMPING_ROBOT_ACTUATION, ACTUATION_WORDS, ACTUATION_KEYS, 3),
        0.005,
        0.05,
        |text| {
            check_export(text);
            let t: &str = text;
            actuation_with_muscle(t, EXPORT_NAME, &MuscleExport::default()).is_ok()
        },
    );
}

#[test]
fn export_raw() {
    fuzz(
        "export_raw",
        raw_mutations(
            JUMPING_ROBOT_ACTUATION,
            &[
                "[muscle]",
                "[[muscle]]",
                "[muscle.x]",
                "[ muscle ]",
                "#",
                "'''",
                "\"\"\"",
            ],
        ),
        0.005,
        0.05,
        |bytes| {
            check_export(&lossy(bytes));
            let t = &lossy(bytes);
            actuation_with_muscle(t, EXPORT_NAME, &MuscleExport::default()).is_ok()
        },
    );
}
