//! Fuzz tests of the string readers: quantity strings (`units::parse` for every dimension and
//! `units::toml_quantity`), `--valves` specs (`parse_valve_windows`, then `resolve_valves`
//! against the built-in robot), `--shard` specs (`Shard::parse`) and `--terms` specs
//! (`Terms::parse`). Inputs are built from the grammar's pieces (numbers, fractions, units,
//! separators, groups) or are raw edits of valid specs and random text.

mod fuzz_common;

use fuzz_common::*;
use pamkit::calib::polynomial::{MAX_POWER, Terms};
use pamkit::description::scenario::{parse_valve_windows, resolve_valves};
use pamkit::design::studies::parts::Shard;
use pamkit::units::{self, Dimension};
use proptest::prelude::*;
use proptest::sample::select;

/// Quantity strings: grammar-built, random text, or lossy random bytes.
fn quantity_input() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => quantity_text(),
        1 => (number_text(), number_text()).prop_map(|(a, b)| format!("{a}/{b} in")),
        1 => "\\PC{0,16}",
        1 => proptest::collection::vec(any::<u8>(), 0..24).prop_map(|b| lossy(&b)),
        1 => raw_mutations("1 3/16 in", &["/", " ", "e", "-", "psi", "abs", "·"]).prop_map(|b| lossy(&b)),
    ]
}

/// The quantity properties: a parse is finite (absolute pressures ≥ 0) or an error quoting
/// the input; `toml_quantity` agrees with `parse` on strings and refuses non-finite numbers.
fn check_quantity(input: &str) {
    for dim in DIMENSIONS {
        match units::parse(input, dim) {
            Ok(x) => {
                assert!(x.is_finite(), "{input:?} as {dim:?} gave {x}");
                assert!(
                    dim != Dimension::Pressure || x >= 0.0,
                    "{input:?}: negative absolute pressure {x}"
                );
                assert_eq!(units::toml_quantity(&toml::Value::String(input.into()), dim), Ok(x));
            }
            Err(e) => {
                let shown = message(&e);
                assert!(
                    shown.contains(&format!("{input:?}")),
                    "error does not quote the input: {shown}"
                );
                assert!(units::toml_quantity(&toml::Value::String(input.into()), dim).is_err());
            }
        }
    }
}

/// `--valves` specs: groups of group=open:close joined by commas, with odd groups and times.
fn valves_input() -> impl Strategy<Value = String> {
    let group = select(vec![
        "knee", "hip", "all", "knee_r", "hip_l", "elbow", "", " ", "k=", "a b",
    ]);
    let time = prop_oneof![3 => quantity_text(), 2 => number_text(), 1 => Just(String::new())];
    let item = (
        group,
        time.clone(),
        time,
        select(vec![":", "::", "", ";", ":0:"]),
        select(vec!["=", "==", ""]),
    )
        .prop_map(|(g, o, c, colon, eq)| format!("{g}{eq}{o}{colon}{c}"));
    prop_oneof![
        5 => (proptest::collection::vec(item, 1..4), select(vec![",", ", ", ",,"])).prop_map(|(v, s)| v.join(s)),
        2 => raw_mutations("knee=0:0.15, hip = 20ms:150ms", &["=", ":", ",", "ms", "-", "all"]).prop_map(|b| lossy(&b)),
        1 => "\\PC{0,20}",
    ]
}

/// The `--valves` properties: an accepted spec has unique non-empty groups with finite,
/// non-negative, ordered times, and resolves against the robot or names a group; an error
/// names the spec, an item or a group.
fn check_valves(spec: &str) {
    match parse_valve_windows(spec) {
        Ok(v) => {
            assert_finite("valve windows", &v);
            for (i, (k, s)) in v.iter().enumerate() {
                assert!(
                    !k.is_empty() && v[..i].iter().all(|(o, _)| o != k),
                    "{spec:?}: group {k:?}"
                );
                let ev = s.events();
                assert!(ev.iter().all(|e| e.time >= 0.0), "{spec:?}: {ev:?}");
                assert!(ev.windows(2).all(|w| w[0].time <= w[1].time), "{spec:?}: {ev:?}");
            }
            let joints = ["knee_r", "hip_r", "hip_l", "knee_l"];
            match resolve_valves(&v, &joints) {
                Ok(r) => assert!(r.iter().all(|(j, _)| joints.contains(&j.as_str()))),
                Err(m) => assert!(v.iter().any(|(k, _)| m.contains(k.as_str())), "{m}"),
            }
        }
        Err(m) => {
            let named = m.contains(&format!("{spec:?}"))
                || spec.split(',').any(|item| {
                    let item = item.trim();
                    let key = item.split_once('=').map_or(item, |(k, _)| k.trim());
                    (!item.is_empty() && m.contains(item)) || (!key.is_empty() && m.contains(key))
                });
            assert!(
                named,
                "error names neither the spec, an item nor a group: {m} (spec {spec:?})"
            );
        }
    }
}

/// `--shard` specs.
fn shard_input() -> impl Strategy<Value = String> {
    let n = prop_oneof![
        select(vec![
            "0",
            "1",
            "3",
            "-1",
            "",
            " 2 ",
            "18446744073709551615",
            "18446744073709551616",
            "1e3",
            "+1"
        ])
        .prop_map(str::to_string),
        any::<u64>().prop_map(|x| x.to_string()),
        (0u64..10).prop_map(|x| x.to_string()),
    ];
    prop_oneof![
        4 => (n.clone(), select(vec!["/", "//", " / ", ":"]), n).prop_map(|(a, s, b)| format!("{a}{s}{b}")),
        1 => "\\PC{0,10}",
    ]
}

fn check_shard(spec: &str) {
    match Shard::parse(spec) {
        Ok(s) => {
            assert!(s.index < s.count, "{spec:?}: {s:?}");
            for len in [0, 1, 7, 1000] {
                if let Ok(r) = s.range(len) {
                    assert!(r.start <= r.end && r.end <= len, "{spec:?} of {len}: {r:?}");
                }
            }
        }
        Err(m) => assert!(m.contains(&format!("{spec:?}")) || m.contains("shard"), "{m}"),
    }
}

/// `--terms` specs: named sets, degrees I,J, tensor I,J, digit pairs, with huge numbers.
fn terms_input() -> impl Strategy<Value = String> {
    let n = prop_oneof![
        3 => (0u32..12).prop_map(|x| x.to_string()),
        1 => select(vec!["4294967295", "4294967296", "100000", "-1", "", " 3"]).prop_map(str::to_string),
        1 => any::<u32>().prop_map(|x| x.to_string()),
    ];
    let pair = proptest::collection::vec((0u32..11, 0u32..11), 0..6)
        .prop_map(|v| v.iter().map(|(a, b)| format!("{a}{b}")).collect::<Vec<_>>().join(" "));
    prop_oneof![
        1 => select(vec!["eq4.17", "eq_4_17", "4.17", "cubic", " cubic ", "tensor", "tensor ", ""]).prop_map(str::to_string),
        3 => (n.clone(), n.clone()).prop_map(|(a, b)| format!("{a},{b}")),
        3 => (n.clone(), n).prop_map(|(a, b)| format!("tensor {a},{b}")),
        3 => pair,
        1 => "\\PC{0,12}",
    ]
}

fn check_terms(spec: &str) {
    match Terms::parse(spec) {
        Ok(t) => {
            assert!(!t.0.is_empty(), "{spec:?}: no terms");
            assert!(
                t.0.iter().all(|&(i, j)| i <= MAX_POWER && j <= MAX_POWER),
                "{spec:?}: {t:?}"
            );
            for (k, x) in t.0.iter().enumerate() {
                assert!(!t.0[..k].contains(x), "{spec:?}: term {x:?} twice");
            }
        }
        Err(m) => {
            let s = spec.trim();
            let named = m.contains(s)
                || s.split_whitespace().any(|tok| m.contains(tok))
                || m.contains("empty term set")
                || m.contains("powers above");
            assert!(named, "error names neither the spec nor a term: {m} (spec {spec:?})");
        }
    }
}

#[test]
fn the_string_readers_pass_on_valid_input_and_the_checks_can_fail() {
    check_quantity("3/16 in");
    check_quantity("65 psi");
    check_valves("knee=0:0.15, hip = 20ms:150ms");
    check_shard("1/4");
    check_terms("eq4.17");
    check_terms("tensor 3,1");
    assert_eq!(Terms::parse("3,3").unwrap().0.len(), 10);
    let bad = std::panic::catch_unwind(|| check_quantity("\0"));
    assert!(bad.is_ok(), "a NUL is an error quoting it");
}

#[test]
fn unit_strings() {
    fuzz("unit_strings", quantity_input(), 0.005, 0.05, |input| {
        check_quantity(input);
        units::parse(input, Dimension::Length).is_ok()
    });
}

#[test]
fn valves_specs() {
    fuzz("valves_specs", valves_input(), 0.005, 0.05, |spec| {
        check_valves(spec);
        parse_valve_windows(spec).is_ok()
    });
}

#[test]
fn shard_specs() {
    fuzz("shard_specs", shard_input(), 0.005, 0.05, |spec| {
        check_shard(spec);
        Shard::parse(spec).is_ok()
    });
}

#[test]
fn terms_specs() {
    fuzz("terms_specs", terms_input(), 0.005, 0.05, |spec| {
        check_terms(spec);
        Terms::parse(spec).is_ok()
    });
}
