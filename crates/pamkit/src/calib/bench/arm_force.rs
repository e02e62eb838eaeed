//! Static force experiments (thesis §3.2.2, Table 3.3): the end effector against a fixed
//! obstacle at four workspace locations. Experiment 1 commands a 20-cm displacement into the
//! obstacle over 10 s and back over 10 s (agonist pressure up, antagonist down, so the
//! antagonist goes slack); experiment 2 ramps the agonist only, the antagonist held.

use super::arm_log::ArmLog;
use super::arm_trial::{Step, hold, lerp4, run_trials, smoothstep};
use super::commands::{pressures_for_point, pressures_for_pose};
use super::equilibrium::joint_equilibrium;
use super::muscle::{BenchMuscle, P_GAUGE_SUPPLY};
use super::noise::Noise;
use super::rig::{Reading, Truth};
use super::{BASELINE_WINDOW_S, Dataset, SAMPLE_HZ};
use crate::calib::arm::Arm2Dof;
use rand_chacha::ChaCha8Rng;

/// Repeats per location (chosen: "a few"); trial t (1-based) is at location (t − 1) / 3.
pub const FORCE_REPEATS: usize = 3;
/// Commanded displacement into the obstacle, m (thesis §3.2.2).
pub const FORCE_DISPLACEMENT_M: f64 = 0.20;
/// Duration of each ramp (out, then back), s (thesis §3.2.2).
pub const FORCE_RAMP_S: f64 = 10.0;
/// Move from the nominal pose to the contact pose, s (chosen).
pub const FORCE_APPROACH_S: f64 = 2.0;
/// Settle at the contact pose before the obstacle holds the end effector, s (chosen).
pub const FORCE_SETTLE_S: f64 = 1.0;

/// cos 20°, sin 20°.
const C20: f64 = 0.939_692_620_785_908_4;
const S20: f64 = 0.342_020_143_325_668_7;

/// One obstacle location.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceLocation {
    /// "top", "left", "right" or "bottom".
    pub name: &'static str,
    /// Commanded contact pose, offset from the nominal angles, deg.
    pub contact_offset_deg: [f64; 2],
    /// Unit direction of the commanded displacement (into the obstacle), base frame.
    pub direction: [f64; 2],
}

/// The four locations (chosen; thesis §3.2.2 names top, left, right and bottom). Each contact
/// pose is the furthest one (on a 2° grid) from which the whole 20-cm commanded line stays
/// within ±40° of nominal at both joints and the elbow stays above 25° (q2 offset ≥ −20°, away
/// from the outstretched singularity where Eq. 3.2 amplifies torques into large forces). The workspace band is only ~16 cm deep in x, so the left and right
/// displacements are tilted 20° from the x axis ("approximately perpendicular").
pub const FORCE_LOCATIONS: [ForceLocation; 4] = [
    ForceLocation {
        name: "top",
        contact_offset_deg: [40.0, 2.0],
        direction: [0.0, -1.0],
    },
    ForceLocation {
        name: "left",
        contact_offset_deg: [40.0, 38.0],
        direction: [C20, -S20],
    },
    ForceLocation {
        name: "right",
        contact_offset_deg: [32.0, -18.0],
        direction: [-C20, S20],
    },
    ForceLocation {
        name: "bottom",
        contact_offset_deg: [-32.0, -18.0],
        direction: [0.0, 1.0],
    },
];

/// The two control schemes of thesis §3.2.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceExperiment {
    /// Experiment 1: commanded displacement (antagonist pressure falls, it goes slack).
    CommandedDisplacement,
    /// Experiment 2: agonist ramp with the antagonist pressure fixed.
    FixedAntagonist,
}

impl ForceExperiment {
    /// Dataset stem.
    pub fn stem(self) -> &'static str {
        match self {
            ForceExperiment::CommandedDisplacement => "arm_force_commanded",
            ForceExperiment::FixedAntagonist => "arm_force_fixed_antagonist",
        }
    }
}

impl ForceLocation {
    /// Virtual bench: the commanded contact pose, rad.
    pub fn contact_pose(&self, arm: &Arm2Dof) -> [f64; 2] {
        std::array::from_fn(|j| arm.nominal_angles[j] + self.contact_offset_deg[j].to_radians())
    }

    /// Virtual bench: the commanded point `s` (0–1) of the way along the displacement, m.
    pub fn commanded_point(&self, arm: &Arm2Dof, s: f64) -> [f64; 2] {
        let x = arm.end_effector(self.contact_pose(arm));
        let d = FORCE_DISPLACEMENT_M * s;
        [x[0] + d * self.direction[0], x[1] + d * self.direction[1]]
    }
}

/// Setpoints at fraction `s` of the commanded displacement (experiment 1).
fn displacement_setpoints(arm: &Arm2Dof, loc: &ForceLocation, s: f64) -> [f64; 4] {
    let contact = pressures_for_pose(arm, loc.contact_pose(arm));
    pressures_for_point(arm, loc.commanded_point(arm, s)).unwrap_or(contact)
}

/// Virtual bench: experiment 2's peak setpoints: at each joint the agonist (the muscle whose
/// commanded contraction grows along the displacement) rises until, with the antagonist held
/// at its contact pressure, the joint torque on the true muscles at the landed contact pose
/// equals experiment 1's peak torque there (the thesis raised the agonist pressures "to achieve
/// end-effector forces similar in magnitude"); capped at the supply pressure.
pub fn fixed_antagonist_peak(arm: &Arm2Dof, loc: &ForceLocation) -> [f64; 4] {
    let muscles = BenchMuscle::four();
    let contact = pressures_for_pose(arm, loc.contact_pose(arm));
    let peak1 = displacement_setpoints(arm, loc, 1.0);
    let target = arm
        .inverse_kinematics(loc.commanded_point(arm, 1.0), false)
        .unwrap_or(loc.contact_pose(arm));
    let mut out = contact;
    for j in 0..2 {
        let (l, r_idx) = (2 * j, 2 * j + 1);
        let at = |p: [f64; 4]| [muscles[l].inflated(p[l]), muscles[r_idx].inflated(p[r_idx])];
        let landed_in = at(contact);
        let q = joint_equilibrium(arm, j, [&landed_in[0], &landed_in[1]], 0.0, arm.nominal_angles[j]);
        let c = arm.muscle_contractions(j, q).unwrap_or([arm.nominal_contraction; 2]);
        let r = arm.pulley_radius[j];
        let exp1 = at(peak1);
        let tau1 = Arm2Dof::joint_torque(exp1[0].force(c[0]), exp1[1].force(c[1]), r).abs();
        let (ag, ant) = if target[j] > loc.contact_pose(arm)[j] {
            (0, 1)
        } else {
            (1, 0)
        };
        let idx = [l, r_idx];
        let needed = muscles[idx[ant]].force(contact[idx[ant]], c[ant]) + tau1 / r;
        let (mut lo, mut hi) = (contact[idx[ag]], P_GAUGE_SUPPLY);
        if muscles[idx[ag]].force(hi, c[ag]) <= needed {
            out[idx[ag]] = hi;
            continue;
        }
        while hi - lo > 1e-6 {
            let mid = 0.5 * (lo + hi);
            if muscles[idx[ag]].force(mid, c[ag]) < needed {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        out[idx[ag]] = 0.5 * (lo + hi);
    }
    out
}

/// Virtual bench: one trial's script: the nominal window, the approach to the contact pose,
/// a settle, then (in contact) the ramp out over 10 s and back over 10 s.
pub fn force_trial(arm: &Arm2Dof, loc: &ForceLocation, experiment: ForceExperiment) -> Vec<Step> {
    let nominal = pressures_for_pose(arm, arm.nominal_angles);
    let contact_q = loc.contact_pose(arm);
    let contact = pressures_for_pose(arm, contact_q);
    let mut steps = hold(nominal, BASELINE_WINDOW_S, false, 0);
    let n = (FORCE_APPROACH_S * SAMPLE_HZ).round() as usize;
    for k in 1..=n {
        let s = smoothstep(k as f64 / n as f64);
        let q = std::array::from_fn(|j| arm.nominal_angles[j] + (contact_q[j] - arm.nominal_angles[j]) * s);
        steps.push(Step {
            setpoints: pressures_for_pose(arm, q),
            contact: false,
            point: 0,
            logged: true,
        });
    }
    steps.extend(hold(contact, FORCE_SETTLE_S, false, 0));
    let peak2 = fixed_antagonist_peak(arm, loc);
    let n = (FORCE_RAMP_S * SAMPLE_HZ).round() as usize;
    for k in 1..=2 * n {
        let s = if k <= n {
            k as f64 / n as f64
        } else {
            (2 * n - k) as f64 / n as f64
        };
        let setpoints = match experiment {
            ForceExperiment::CommandedDisplacement => displacement_setpoints(arm, loc, s),
            ForceExperiment::FixedAntagonist => lerp4(contact, peak2, s),
        };
        steps.push(Step {
            setpoints,
            contact: true,
            point: 0,
            logged: true,
        });
    }
    steps
}

pub(crate) fn run(
    experiment: ForceExperiment,
    noise: &Noise,
    rng: &mut ChaCha8Rng,
    observe: &mut dyn FnMut(&Truth, &Reading),
) -> ArmLog {
    let arm = Arm2Dof::thesis();
    let trials: Vec<Vec<Step>> = FORCE_LOCATIONS
        .iter()
        .flat_map(|loc| std::iter::repeat_n(force_trial(&arm, loc, experiment), FORCE_REPEATS))
        .collect();
    run_trials(noise, rng, &trials, false, observe)
}

/// Virtual bench: the `arm_force_commanded` or `arm_force_fixed_antagonist` dataset.
pub fn arm_force(experiment: ForceExperiment, noise: &Noise, rng: &mut ChaCha8Rng) -> Dataset {
    let scheme = match experiment {
        ForceExperiment::CommandedDisplacement => {
            "experiment 1: pressures commanded along a 20-cm line into the obstacle over 10 s and back over 10 s \
             (agonist up, antagonist down until slack)"
        }
        ForceExperiment::FixedAntagonist => {
            "experiment 2: agonist pressures ramped over 10 s and back over 10 s, antagonists held at their contact \
             pressures"
        }
    };
    let names: Vec<&str> = FORCE_LOCATIONS.iter().map(|l| l.name).collect();
    run(experiment, noise, rng, &mut |_, _| {}).into_dataset(
        experiment.stem(),
        format!(
            "Virtual 2-DOF arm (thesis §3.2.2 static force {scheme}). Trials 1–{} = locations {names:?} × \
             {FORCE_REPEATS} repeats (trial t at location (t-1)/{FORCE_REPEATS}). Each trial: {BASELINE_WINDOW_S}-s \
             window at the nominal pose, {FORCE_APPROACH_S}-s approach and {FORCE_SETTLE_S}-s settle at the contact \
             pose, then the end effector is held by the obstacle for the two {FORCE_RAMP_S}-s ramps. fx/fy: Nano17 \
             force the end effector exerts on the obstacle, base frame, zero before contact; encoders are ground truth.",
            FORCE_LOCATIONS.len() * FORCE_REPEATS
        ),
        noise.logger_decimals,
    )
}
