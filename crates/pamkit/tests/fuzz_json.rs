//! Fuzz tests of the JSON readers of the design studies: swarm checkpoints
//! (`parse_checkpoint`, then resuming the swarm from the state read) and the part files of
//! sharded runs (`PartFile::parse`, then `merge_parts` with its sibling parts), with
//! structure-aware edits of files the library writes (retyped, deleted, renamed, duplicated
//! keys; zero, negative, huge and fractional numbers) and raw edits.

mod fuzz_common;

use fuzz_common::*;
use pamkit::design::studies::parts::{Merged, PartFile, RestartRun, Shard, SwarmPart, SweepPart, merge_parts};
use pamkit::design::studies::swarm::SwarmOutcome;
use pamkit::design::studies::{checkpoint_json, parse_checkpoint};
use pamkit::design::{Bound, Evaluation, PsoSettings, pso_run};
use proptest::prelude::*;
use std::sync::OnceLock;

fn settings() -> PsoSettings {
    PsoSettings {
        particles: 3,
        iterations: 4,
        seed: 7,
        ..PsoSettings::default()
    }
}

/// A checkpoint after two iterations of a 3-particle, 2-variable swarm.
fn checkpoint() -> &'static str {
    static C: OnceLock<String> = OnceLock::new();
    C.get_or_init(|| {
        let s = PsoSettings {
            iterations: 2,
            ..settings()
        };
        let st = pso_run(&s, &bounds(), None, &|| (), &|_, x: &[f64]| x[0] * x[0] + x[1], |_| {
            true
        })
        .unwrap();
        checkpoint_json("cam", &settings(), &st)
    })
}

fn bounds() -> Vec<Bound> {
    vec![Bound::linear(-1.0, 1.0), Bound::log(1e-3, 1.0)]
}

fn eval(h: f64) -> Evaluation {
    Evaluation {
        cost: -h,
        feasible: true,
        lifted_off: true,
        jump_height: h,
        com_rise: 0.9 * h,
        liftoff_time: f64::NAN,
        air_used: 1e-4,
        peak_pressure_gauge: 4e5,
    }
}

/// The two part files of a 5-evaluation sweep and of a 3-restart swarm, as (name, text).
fn parts() -> &'static [(String, String)] {
    static P: OnceLock<Vec<(String, String)>> = OnceLock::new();
    P.get_or_init(|| {
        let all: Vec<Evaluation> = (0..5).map(|i| eval(0.01 * i as f64)).collect();
        let mut out = Vec::new();
        for i in 0..2 {
            let shard = Shard { index: i, count: 2 };
            let r = shard.range(5).unwrap();
            let p = PartFile::Sweep(SweepPart::new("pulley", 5, shard, r.clone(), 5, &all[r]));
            out.push((shard.file_name("pulley", "part"), p.to_json()));
        }
        for i in 0..2 {
            let shard = Shard { index: i, count: 2 };
            let r = shard.range(3).unwrap();
            let runs: Vec<(usize, SwarmOutcome)> = r
                .clone()
                .map(|k| {
                    (
                        k,
                        SwarmOutcome {
                            best: vec![0.04, 0.1 * k as f64],
                            eval: eval(0.2 + 0.01 * k as f64),
                            history: vec![(0.0, 0.1), (1.0, 0.2)],
                            evaluations: 40,
                            stopped_early: false,
                        },
                    )
                })
                .collect();
            let p = PartFile::Swarm(SwarmPart::new("cam", (20, 2, 1), 3, shard, r, &runs));
            out.push((shard.file_name("cam", "swarm"), p.to_json()));
        }
        out
    })
}

const JSON_WORDS: &[&str] = &["cam", "combined", "pulley", "stiffness", "timing", "swarm", "sweep", ""];
const JSON_KEYS: &[&str] = &[
    "study",
    "kind",
    "particles",
    "iterations",
    "seed",
    "iteration",
    "evaluations",
    "positions",
    "velocities",
    "best_positions",
    "best_values",
    "global_best",
    "global_best_value",
    "points",
    "shard",
    "range",
    "total",
    "runs",
    "restart",
    "best",
    "cost",
    "history",
    "stopped_early",
    "restarts",
];

/// Structure-aware edits of a JSON text.
fn json_mutations(text: &str) -> impl Strategy<Value = String> {
    let root: serde_json::Value = serde_json::from_str(text).expect("valid JSON");
    let (mut keys, mut words) = vocabulary(&root, |v| v.as_str().map(str::to_string));
    keys.extend(JSON_KEYS.iter().map(|k| k.to_string()));
    words.extend(JSON_WORDS.iter().map(|k| k.to_string()));
    tree_ops(keys.clone(), json_value(words, keys), 4).prop_map(move |ops| {
        let mut doc = root.clone();
        apply_tree_ops(&mut doc, &ops);
        doc.to_string()
    })
}

const CHECKPOINT_NAME: &str = "fuzz/cam.checkpoint.json";

/// The checkpoint properties: no panic; an error names the file (a `json` key exactly when the
/// text is not a checkpoint's JSON); an accepted state holds finite positions and velocities
/// (best values may be +∞, "nothing found yet", never NaN), and the swarm resumes from it or
/// refuses it with an error.
fn check_checkpoint(text: &str) {
    let st = match parse_checkpoint(text, CHECKPOINT_NAME, "cam", &settings()) {
        Err(e) => {
            let shown = message(&e);
            assert!(shown.contains(CHECKPOINT_NAME) && shown.contains(&e.key), "{shown}");
            if serde_json::from_str::<serde_json::Value>(text).is_err() {
                assert_eq!(e.key, "json", "{shown}");
            }
            return;
        }
        Ok(st) => st,
    };
    assert_finite(
        "checkpoint",
        &(&st.positions, &st.velocities, &st.best_positions, &st.global_best),
    );
    assert!(
        st.best_values
            .iter()
            .chain([&st.global_best_value])
            .all(|v| !v.is_nan())
    );
    if st.iteration < settings().iterations {
        let f = |_: &mut (), x: &[f64]| x[0] * x[0] + x[1];
        if let Ok(end) = pso_run(&settings(), &bounds(), Some(st), &|| (), &f, |_| true) {
            assert_eq!(end.iteration, settings().iterations);
            assert_finite("resumed swarm", &(&end.positions, &end.velocities));
        }
    }
}

/// The part-file properties: no panic; an error names the file; an accepted part merges with
/// the other parts of its run into the whole result, or gives an error naming a part or the
/// study.
fn check_part(text: &str, index: usize) {
    let name = "fuzz/edited.part.json";
    let part = match PartFile::parse(text, name) {
        Err(e) => {
            let shown = message(&e);
            assert!(shown.contains(name) && shown.contains(&e.key), "{shown}");
            return;
        }
        Ok(p) => p,
    };
    match &part {
        PartFile::Sweep(p) => assert_finite("sweep part", &(&p.shard, &p.range)),
        PartFile::Swarm(p) => {
            let runs: Vec<&RestartRun> = p.runs.iter().collect();
            assert_finite(
                "swarm part",
                &runs.iter().map(|r| (&r.best, r.cost, &r.history)).collect::<Vec<_>>(),
            );
        }
    }
    let all = parts();
    let group = if index < 2 { 0..2 } else { 2..4 };
    let mut set: Vec<(String, PartFile)> = group
        .filter(|&k| k != index)
        .map(|k| {
            (
                all[k].0.clone(),
                PartFile::parse(&all[k].1, &all[k].0).expect("a written part"),
            )
        })
        .collect();
    // The edited part first: merging takes the study's header from the first part.
    set.insert(0, (name.to_string(), part));
    let names: Vec<String> = set.iter().map(|(n, _)| n.clone()).collect();
    let alone = vec![set[0].clone()];
    for set in [alone, set] {
        check_merge(set, &names);
    }
}

/// Merging gives the whole result with finite costs, or an error naming a part or the study.
fn check_merge(set: Vec<(String, PartFile)>, names: &[String]) {
    let studies: Vec<String> = set
        .iter()
        .map(|(_, p)| match p {
            PartFile::Sweep(p) => p.study.clone(),
            PartFile::Swarm(p) => p.study.clone(),
        })
        .collect();
    match merge_parts(set) {
        Err(e) => {
            let shown = message(&e);
            assert!(
                names.iter().chain(&studies).any(|n| shown.contains(n.as_str())),
                "a merge error names no part and no study: {shown}"
            );
        }
        Ok(Merged::Sweep(m)) => assert!(m.evaluations.iter().all(|e| e.cost.is_finite())),
        Ok(Merged::Swarm(m)) => assert_finite("merged swarm", &(&m.best.best, m.best.eval.cost, &m.best.history)),
    }
}

#[test]
fn the_written_files_load_and_merge() {
    check_checkpoint(checkpoint());
    assert!(parse_checkpoint(checkpoint(), "c", "cam", &settings()).is_ok());
    for (k, (_, text)) in parts().iter().enumerate() {
        check_part(text, k);
        let root: serde_json::Value = serde_json::from_str(text).unwrap();
        let mut doc = root.clone();
        apply_tree_ops(&mut doc, &[TreeOp::Delete(0)]);
        assert_ne!(doc, root, "a delete changes the part");
    }
    // A part claiming a huge sweep is an error, not an allocation of that size.
    let huge = parts()[0].1.replace("\"total\": 5", "\"total\": 18446744073709551615");
    assert_ne!(huge, parts()[0].1);
    let p = PartFile::parse(&huge, "huge.json").unwrap();
    assert!(merge_parts(vec![("huge.json".into(), p)]).is_err());
    let sweep: Vec<(String, PartFile)> = parts()[..2]
        .iter()
        .map(|(n, t)| (n.clone(), PartFile::parse(t, n).unwrap()))
        .collect();
    assert!(matches!(merge_parts(sweep), Ok(Merged::Sweep(m)) if m.evaluations.len() == 5));
}

#[test]
fn checkpoint_structured() {
    fuzz(
        "checkpoint_structured",
        json_mutations(checkpoint()),
        0.005,
        0.05,
        |text| {
            check_checkpoint(text);
            parse_checkpoint(text, "c", "cam", &settings()).is_ok()
        },
    );
}

#[test]
fn checkpoint_raw() {
    fuzz(
        "checkpoint_raw",
        raw_mutations(
            checkpoint(),
            &["null", "1e400", "-1", "[]", "{}", ":", "0.5", "18446744073709551615"],
        ),
        0.005,
        0.05,
        |bytes| {
            check_checkpoint(&lossy(bytes));
            parse_checkpoint(&lossy(bytes), "c", "cam", &settings()).is_ok()
        },
    );
}

#[test]
fn part_structured() {
    fuzz(
        "part_structured",
        (0..4usize).prop_flat_map(|k| (Just(k), json_mutations(&parts()[k].1))),
        0.005,
        0.05,
        |(k, text)| {
            check_part(text, *k);
            PartFile::parse(text, "p").is_ok()
        },
    );
}

#[test]
fn part_raw() {
    fuzz(
        "part_raw",
        (0..4usize).prop_flat_map(|k| {
            (
                Just(k),
                raw_mutations(
                    &parts()[k].1,
                    &["null", "1e400", "-1", "[]", "{}", "\"swarm\"", "18446744073709551615"],
                ),
            )
        }),
        0.005,
        0.05,
        |(k, bytes)| {
            check_part(&lossy(bytes), *k);
            PartFile::parse(&lossy(bytes), "p").is_ok()
        },
    );
}
