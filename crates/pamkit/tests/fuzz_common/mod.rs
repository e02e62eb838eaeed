//! Shared parts of the property-based fuzz tests (`tests/fuzz_*.rs`): the proptest settings,
//! structure-aware mutations of TOML, JSON, XML and CSV documents, raw-text and raw-byte
//! mutations, and the checks every loader must pass (no panic, errors that say where, and
//! only finite numbers in what is accepted).
//!
//! Cases per property: 10 000 in release builds (`cargo test --release`, what CI runs), 300 in
//! debug builds; `PAMKIT_FUZZ_CASES` overrides both and `PAMKIT_FUZZ_SEED` changes the fixed
//! seed (`random` for a fresh one) for longer local runs.

#![allow(dead_code)]

use pamkit::units::Dimension;
use proptest::prelude::*;
use proptest::sample::select;
use proptest::test_runner::{Config, RngSeed};

/// Cases per property: 10 000 in release, 300 in debug, or `PAMKIT_FUZZ_CASES`.
pub fn cases() -> u32 {
    std::env::var("PAMKIT_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if cfg!(debug_assertions) { 300 } else { 10_000 })
}

/// The proptest settings: [`cases`], a fixed seed (reproducible CI runs), no regression files
/// written into the tree, and a bounded shrink.
pub fn config() -> Config {
    let seed = match std::env::var("PAMKIT_FUZZ_SEED").as_deref() {
        Ok("random") => RngSeed::Random,
        Ok(s) => RngSeed::Fixed(s.parse().unwrap_or(0x5eed)),
        Err(_) => RngSeed::Fixed(0x5eed),
    };
    Config {
        cases: cases(),
        failure_persistence: None,
        rng_seed: seed,
        max_shrink_iters: 2_000,
        ..Config::default()
    }
}

/// Runs `check` on [`cases`] inputs of `strategy` (failures shrink and panic with the minimal
/// input); `check` says whether the loader accepted the input. At least `min_accepted` and
/// at most `1 − min_rejected` of the cases must be accepted, so both the error properties and
/// the accepted-value properties are exercised (a fuzz test whose inputs were all refused
/// would prove little).
pub fn fuzz<S: Strategy>(
    name: &str,
    strategy: S,
    min_accepted: f64,
    min_rejected: f64,
    check: impl Fn(&S::Value) -> bool,
) where
    S::Value: std::fmt::Debug,
{
    use std::sync::atomic::{AtomicUsize, Ordering};
    let (accepted, total) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let mut runner = proptest::test_runner::TestRunner::new(config());
    let result = runner.run(&strategy, |v| {
        let ok = check(&v);
        total.fetch_add(1, Ordering::Relaxed);
        accepted.fetch_add(usize::from(ok), Ordering::Relaxed);
        Ok(())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    let (a, t) = (accepted.into_inner(), total.into_inner());
    eprintln!("{name}: {a} of {t} cases accepted");
    assert!(t >= cases() as usize, "{name}: only {t} cases ran");
    // Short runs (debug builds) are too small for proportions.
    if t >= 1000 {
        assert!(
            a as f64 >= min_accepted * t as f64,
            "{name}: only {a} of {t} cases were accepted"
        );
        assert!(
            (t - a) as f64 >= min_rejected * t as f64,
            "{name}: only {} of {t} cases were refused",
            t - a
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Checks
// ---------------------------------------------------------------------------------------------

/// An error's message with its whole `source()` chain.
pub fn message(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        s.push_str(" | ");
        s.push_str(&c.to_string());
        cur = c.source();
    }
    s
}

/// Whether a `Debug` rendering holds a non-finite number (`NaN`, `inf`, `-inf`) outside its
/// quoted strings, so names such as "inflate" or "knee_inf" do not count.
pub fn debug_has_nonfinite(debug: &str) -> bool {
    let mut plain = String::with_capacity(debug.len());
    let mut chars = debug.chars();
    while let Some(c) = chars.next() {
        if c == '"' {
            // Skip the string, honouring escapes.
            while let Some(d) = chars.next() {
                match d {
                    '\\' => {
                        chars.next();
                    }
                    '"' => break,
                    _ => {}
                }
            }
            plain.push(' ');
        } else {
            plain.push(c);
        }
    }
    plain
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '.' || c == '-'))
        .any(|t| matches!(t.trim_start_matches('-'), "NaN" | "inf"))
}

/// Panics when `value`'s `Debug` rendering holds a non-finite number.
pub fn assert_finite(what: &str, value: &impl std::fmt::Debug) {
    let d = format!("{value:?}");
    assert!(
        !debug_has_nonfinite(&d),
        "{what} accepted with a non-finite number: {d}"
    );
}

/// A dotted key path such as `actuator[2].transmission.radius` as segments.
pub fn key_segments(key: &str) -> Vec<Seg> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if !name.is_empty() {
            out.push(Seg::Key(name.to_string()));
        }
        for idx in rest.split('[') {
            if let Some(i) = idx
                .trim_end_matches(']')
                .parse::<usize>()
                .ok()
                .filter(|_| !idx.is_empty())
            {
                out.push(Seg::Idx(i));
            }
        }
    }
    out
}

/// Whether the dotted key `rest` leads through `node` to (at most) one last segment that need
/// not exist (a missing key): table keys may themselves hold dots, so every split is tried.
pub fn key_leads_somewhere<T: Tree>(node: &T, rest: &str, index_base: usize) -> bool {
    let single = !rest.contains('.') && !rest[rest.find('[').map_or(rest.len(), |i| i + 1)..].contains('[');
    single
        || node.steps().iter().any(|s| {
            let tok = match s {
                Seg::Key(k) => k.clone(),
                Seg::Idx(i) => format!("[{}]", i + index_base),
            };
            let Some(after) = rest.strip_prefix(tok.as_str()) else {
                return false;
            };
            let next = match after.strip_prefix('.') {
                Some(a) => a,
                None if after.is_empty() || after.starts_with('[') => after,
                None => return false,
            };
            after.is_empty() || node.child(s).is_some_and(|c| key_leads_somewhere(c, next, index_base))
        })
}

/// Checks the error of a keyed (TOML) loader: the message names `source_name` and the key;
/// the key is `syntax_key` exactly when the text is not TOML, and otherwise every segment of
/// it but the last exists in the document (array indices counted from `index_base`).
pub fn check_keyed_error(text: &str, source_name: &str, key: &str, shown: &str, syntax_key: &str, index_base: usize) {
    assert!(
        shown.contains(source_name),
        "error does not name the file {source_name:?}: {shown}"
    );
    assert!(shown.contains(key), "error does not show its key {key:?}: {shown}");
    let doc = text.parse::<toml::Table>();
    assert!(
        !key.is_empty() || doc.as_ref().is_ok_and(|t| t.contains_key("")),
        "error names no key: {shown}"
    );
    assert_eq!(
        key == syntax_key,
        doc.is_err(),
        "key {key:?} for a text that {} TOML: {shown}\n--- text ---\n{text}",
        if doc.is_err() { "is not" } else { "is" }
    );
    if let Ok(t) = doc {
        assert!(
            key_leads_somewhere(&toml::Value::Table(t), key, index_base),
            "error key {key:?} points nowhere in the document: {shown}\n--- text ---\n{text}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Trees: one path machinery for TOML and JSON values
// ---------------------------------------------------------------------------------------------

/// One step of a path into a document: a table key or an array index.
#[derive(Debug, Clone, PartialEq)]
pub enum Seg {
    /// Key of a table.
    Key(String),
    /// Index into an array.
    Idx(usize),
}

/// A document tree (TOML or JSON value) that mutations can walk and edit.
pub trait Tree: Clone + std::fmt::Debug {
    /// The child steps of this node (empty for leaves).
    fn steps(&self) -> Vec<Seg>;
    /// A child.
    fn child(&self, s: &Seg) -> Option<&Self>;
    /// A child, mutably.
    fn child_mut(&mut self, s: &Seg) -> Option<&mut Self>;
    /// Remove a child (no-op on a leaf).
    fn remove(&mut self, s: &Seg) -> Option<Self>;
    /// Put `v` under `key` (tables) or append it (arrays); false on a leaf.
    fn put(&mut self, key: &str, v: Self) -> bool;
    /// Whether children can be added.
    fn is_container(&self) -> bool;
}

impl Tree for toml::Value {
    fn steps(&self) -> Vec<Seg> {
        match self {
            toml::Value::Table(t) => t.keys().map(|k| Seg::Key(k.clone())).collect(),
            toml::Value::Array(a) => (0..a.len()).map(Seg::Idx).collect(),
            _ => Vec::new(),
        }
    }
    fn child(&self, s: &Seg) -> Option<&Self> {
        match (self, s) {
            (toml::Value::Table(t), Seg::Key(k)) => t.get(k),
            (toml::Value::Array(a), Seg::Idx(i)) => a.get(*i),
            _ => None,
        }
    }
    fn child_mut(&mut self, s: &Seg) -> Option<&mut Self> {
        match (self, s) {
            (toml::Value::Table(t), Seg::Key(k)) => t.get_mut(k),
            (toml::Value::Array(a), Seg::Idx(i)) => a.get_mut(*i),
            _ => None,
        }
    }
    fn remove(&mut self, s: &Seg) -> Option<Self> {
        match (self, s) {
            (toml::Value::Table(t), Seg::Key(k)) => t.remove(k),
            (toml::Value::Array(a), Seg::Idx(i)) if *i < a.len() => Some(a.remove(*i)),
            _ => None,
        }
    }
    fn put(&mut self, key: &str, v: Self) -> bool {
        match self {
            toml::Value::Table(t) => {
                t.insert(key.to_string(), v);
                true
            }
            toml::Value::Array(a) => {
                a.push(v);
                true
            }
            _ => false,
        }
    }
    fn is_container(&self) -> bool {
        matches!(self, toml::Value::Table(_) | toml::Value::Array(_))
    }
}

impl Tree for serde_json::Value {
    fn steps(&self) -> Vec<Seg> {
        match self {
            serde_json::Value::Object(t) => t.keys().map(|k| Seg::Key(k.clone())).collect(),
            serde_json::Value::Array(a) => (0..a.len()).map(Seg::Idx).collect(),
            _ => Vec::new(),
        }
    }
    fn child(&self, s: &Seg) -> Option<&Self> {
        match (self, s) {
            (serde_json::Value::Object(t), Seg::Key(k)) => t.get(k),
            (serde_json::Value::Array(a), Seg::Idx(i)) => a.get(*i),
            _ => None,
        }
    }
    fn child_mut(&mut self, s: &Seg) -> Option<&mut Self> {
        match (self, s) {
            (serde_json::Value::Object(t), Seg::Key(k)) => t.get_mut(k),
            (serde_json::Value::Array(a), Seg::Idx(i)) => a.get_mut(*i),
            _ => None,
        }
    }
    fn remove(&mut self, s: &Seg) -> Option<Self> {
        match (self, s) {
            (serde_json::Value::Object(t), Seg::Key(k)) => t.remove(k),
            (serde_json::Value::Array(a), Seg::Idx(i)) if *i < a.len() => Some(a.remove(*i)),
            _ => None,
        }
    }
    fn put(&mut self, key: &str, v: Self) -> bool {
        match self {
            serde_json::Value::Object(t) => {
                t.insert(key.to_string(), v);
                true
            }
            serde_json::Value::Array(a) => {
                a.push(v);
                true
            }
            _ => false,
        }
    }
    fn is_container(&self) -> bool {
        matches!(self, serde_json::Value::Object(_) | serde_json::Value::Array(_))
    }
}

/// Every node's path below `root` (root excluded), depth first.
pub fn all_paths<T: Tree>(root: &T) -> Vec<Vec<Seg>> {
    let mut out = Vec::new();
    let mut stack = vec![(Vec::new(), root)];
    while let Some((path, node)) = stack.pop() {
        for s in node.steps() {
            if let Some(c) = node.child(&s) {
                let mut p = path.clone();
                p.push(s);
                out.push(p.clone());
                stack.push((p, c));
            }
        }
    }
    out
}

fn node_mut<'a, T: Tree>(root: &'a mut T, path: &[Seg]) -> Option<&'a mut T> {
    let mut cur = root;
    for s in path {
        cur = cur.child_mut(s)?;
    }
    Some(cur)
}

fn node<'a, T: Tree>(root: &'a T, path: &[Seg]) -> Option<&'a T> {
    let mut cur = root;
    for s in path {
        cur = cur.child(s)?;
    }
    Some(cur)
}

/// One structure-aware edit of a document tree; the `usize`s pick nodes modulo their count.
#[derive(Debug, Clone)]
pub enum TreeOp<T> {
    /// Delete a key or array element.
    Delete(usize),
    /// Move a table entry to another key (array elements are deleted instead).
    Rename(usize, String),
    /// Replace a value (retype, random number, unit string, ...).
    Replace(usize, T),
    /// Add a key to a table (or an element to an array); `0` is the root.
    Insert(usize, String, T),
    /// Copy a value under another key of its table, or append a copy to its array.
    Duplicate(usize, String),
    /// Exchange two values.
    Swap(usize, usize),
}

/// Apply edits in order to `root`.
pub fn apply_tree_ops<T: Tree>(root: &mut T, ops: &[TreeOp<T>]) {
    for op in ops {
        let paths = all_paths(root);
        let pick = |i: usize| paths.get(i % paths.len().max(1)).cloned();
        match op {
            TreeOp::Delete(i) => {
                if let Some(p) = pick(*i) {
                    let (last, parent) = p.split_last().expect("non-root path");
                    if let Some(n) = node_mut(root, parent) {
                        n.remove(last);
                    }
                }
            }
            TreeOp::Rename(i, key) => {
                if let Some(p) = pick(*i) {
                    let (last, parent) = p.split_last().expect("non-root path");
                    if let Some(n) = node_mut(root, parent)
                        && let Some(v) = n.remove(last)
                        && matches!(last, Seg::Key(_))
                    {
                        n.put(key, v);
                    }
                }
            }
            TreeOp::Replace(i, v) => {
                if let Some(p) = pick(*i)
                    && let Some(n) = node_mut(root, &p)
                {
                    *n = v.clone();
                }
            }
            TreeOp::Insert(i, key, v) => {
                let containers: Vec<Vec<Seg>> = std::iter::once(Vec::new())
                    .chain(
                        paths
                            .iter()
                            .filter(|p| node(root, p).is_some_and(T::is_container))
                            .cloned(),
                    )
                    .collect();
                let p = &containers[i % containers.len()];
                if let Some(n) = node_mut(root, p) {
                    n.put(key, v.clone());
                }
            }
            TreeOp::Duplicate(i, key) => {
                if let Some(p) = pick(*i) {
                    let (last, parent) = p.split_last().expect("non-root path");
                    let copy = node(root, &p).cloned();
                    if let (Some(n), Some(c)) = (node_mut(root, parent), copy) {
                        match last {
                            Seg::Key(_) => n.put(key, c),
                            Seg::Idx(_) => n.put("", c),
                        };
                    }
                }
            }
            TreeOp::Swap(a, b) => {
                if let (Some(pa), Some(pb)) = (pick(*a), pick(*b)) {
                    // Only unrelated nodes (neither inside the other) can be swapped.
                    if !pa.starts_with(&pb) && !pb.starts_with(&pa) {
                        let va = node(root, &pa).cloned();
                        let vb = node(root, &pb).cloned();
                        if let (Some(va), Some(vb)) = (va, vb) {
                            if let Some(n) = node_mut(root, &pa) {
                                *n = vb;
                            }
                            if let Some(n) = node_mut(root, &pb) {
                                *n = va;
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Up to `max` edits with keys from `keys` (or random) and values from `values`.
pub fn tree_ops<T: Tree + 'static>(
    keys: Vec<String>,
    values: impl Strategy<Value = T> + Clone + 'static,
    max: usize,
) -> impl Strategy<Value = Vec<TreeOp<T>>> {
    let key = prop_oneof![3 => select(keys), 1 => "[a-z_]{0,12}", 1 => "\\PC{0,8}"];
    let op = prop_oneof![
        3 => any::<usize>().prop_map(TreeOp::Delete),
        2 => (any::<usize>(), key.clone()).prop_map(|(i, k)| TreeOp::Rename(i, k)),
        6 => (any::<usize>(), values.clone()).prop_map(|(i, v)| TreeOp::Replace(i, v)),
        2 => (any::<usize>(), key.clone(), values).prop_map(|(i, k, v)| TreeOp::Insert(i, k, v)),
        2 => (any::<usize>(), key).prop_map(|(i, k)| TreeOp::Duplicate(i, k)),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| TreeOp::Swap(a, b)),
    ];
    proptest::collection::vec(op, 1..=max)
}

/// Every key and every string value in a document (the vocabulary of structure-aware edits).
pub fn vocabulary<T: Tree>(root: &T, strings: impl Fn(&T) -> Option<String>) -> (Vec<String>, Vec<String>) {
    let mut keys = vec!["x".to_string()];
    let mut vals = vec![String::new()];
    for p in all_paths(root) {
        if let Some(Seg::Key(k)) = p.last()
            && !keys.contains(k)
        {
            keys.push(k.clone());
        }
        if let Some(s) = node(root, &p).and_then(&strings)
            && !vals.contains(&s)
        {
            vals.push(s);
        }
    }
    (keys, vals)
}

// ---------------------------------------------------------------------------------------------
// Values: numbers, quantity strings, TOML and JSON values
// ---------------------------------------------------------------------------------------------

/// Every dimension, to list every unit spelling.
pub const DIMENSIONS: [Dimension; 18] = [
    Dimension::Length,
    Dimension::Pressure,
    Dimension::Mass,
    Dimension::Time,
    Dimension::Angle,
    Dimension::Stiffness,
    Dimension::TorsionalStiffness,
    Dimension::Volume,
    Dimension::Slope,
    Dimension::Force,
    Dimension::Torque,
    Dimension::MassFlow,
    Dimension::Damping,
    Dimension::Temperature,
    Dimension::Viscosity,
    Dimension::GasConstant,
    Dimension::Voltage,
    Dimension::Dimensionless,
];

/// Every unit spelling pamkit knows, plus near misses and spellings it does not know.
pub fn unit_spellings() -> Vec<String> {
    let mut u: Vec<String> = DIMENSIONS
        .iter()
        .flat_map(|d| d.known_units().iter().map(|s| s.to_string()))
        .collect();
    for s in [
        "",
        "furlong",
        "kpa",
        "PSI",
        "degF",
        "N m",
        "N*m/rad",
        "cm^3",
        "cm3",
        "in3",
        "abs",
        "psi abs",
        "kPa abs abs",
        "%%",
        "mm/s",
        "Hz",
        "°",
        "µm",
        "N·m·s",
        "m/s",
        "1/s",
        "e",
        "e5",
    ] {
        u.push(s.to_string());
    }
    u
}

/// Number texts: ordinary, zero, negative, huge, tiny, NaN- and infinity-like, fractions.
pub fn number_text() -> impl Strategy<Value = String> + Clone {
    prop_oneof![
        3 => select(vec![
            "0", "-0", "1", "-1", "0.15", "60", "65", "1e400", "-1e400", "1e308", "-1e308", "1e-320", "nan", "NaN",
            "inf", "-inf", "infinity", "1/0", "0/0", "3/16", "1 3/16", "-1 1/2", "1e-3", "+5", "1.5e3", "2e", ".5",
            "5.", "1_000", "0x10", "--1", "1e18446744073709551616", "99999999999999999999",
        ])
        .prop_map(str::to_string),
        2 => any::<f64>().prop_map(|x| x.to_string()),
        2 => (-1000i64..1000).prop_map(|x| x.to_string()),
        2 => (-10.0..10.0f64).prop_map(|x| format!("{x:.3}")),
    ]
}

/// Quantity strings: a number text, optional space, a unit spelling (right, wrong or unknown).
pub fn quantity_text() -> impl Strategy<Value = String> + Clone {
    (
        number_text(),
        select(vec!["", " ", "  ", "\t"]),
        select(unit_spellings()),
    )
        .prop_map(|(n, s, u)| format!("{n}{s}{u}"))
}

/// Integers for TOML files: small, zero, negative, extremes.
pub fn int_value() -> impl Strategy<Value = i64> + Clone {
    prop_oneof![
        2 => select(vec![0i64, 1, -1, 2, 3, 9, 10, 100, 5000, i64::MAX, i64::MIN, u32::MAX as i64]),
        1 => any::<i64>(),
        2 => -20i64..200,
    ]
}

/// Floats for TOML files: ordinary, zero, negative, huge, tiny, NaN and infinities.
pub fn float_value() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        3 => select(vec![
            0.0, -0.0, 1.0, -1.0, 0.9, 1e-5, 1e308, -1e308, 5e-324, 1e-300, f64::NAN, f64::INFINITY,
            f64::NEG_INFINITY, f64::MAX, f64::MIN_POSITIVE,
        ]),
        1 => any::<f64>(),
        2 => -10.0..10.0f64,
    ]
}

/// TOML values: numbers, quantity strings, words of the file's vocabulary, random strings,
/// booleans, a datetime, and small arrays and tables of those.
pub fn toml_value(words: Vec<String>, keys: Vec<String>) -> impl Strategy<Value = toml::Value> + Clone {
    let leaf = prop_oneof![
        2 => int_value().prop_map(toml::Value::Integer),
        2 => float_value().prop_map(toml::Value::Float),
        4 => quantity_text().prop_map(toml::Value::String),
        3 => select(words).prop_map(toml::Value::String),
        1 => "\\PC{0,10}".prop_map(toml::Value::String),
        1 => any::<bool>().prop_map(toml::Value::Boolean),
        1 => Just(toml::Value::Datetime("1979-05-27T07:32:00Z".parse().expect("a datetime"))),
    ];
    leaf.prop_recursive(2, 12, 4, move |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..4).prop_map(toml::Value::Array),
            proptest::collection::vec((select(keys.clone()), inner), 0..4)
                .prop_map(|kv| toml::Value::Table(kv.into_iter().collect())),
        ]
    })
}

/// JSON values: numbers (zero, negative, huge, fractional), words, null, booleans, and small
/// arrays and objects of those.
pub fn json_value(words: Vec<String>, keys: Vec<String>) -> impl Strategy<Value = serde_json::Value> + Clone {
    let num = prop_oneof![
        select(vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            2.0,
            1e308,
            -1e308,
            1e-320,
            9007199254740993.0
        ]),
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
        -5.0..5.0f64,
    ]
    .prop_map(|x| serde_json::json!(x));
    let int = prop_oneof![
        2 => select(vec![0i64, 1, -1, 2, 3, 7, i64::MAX, i64::MIN]).prop_map(|x| serde_json::json!(x)),
        2 => select(vec![u64::MAX, u64::MAX - 1, 1 << 53, 1 << 40]).prop_map(|x| serde_json::json!(x)),
        1 => (0i64..20).prop_map(|x| serde_json::json!(x)),
    ];
    let leaf = prop_oneof![
        3 => num,
        3 => int,
        2 => select(words).prop_map(serde_json::Value::String),
        1 => "\\PC{0,8}".prop_map(serde_json::Value::String),
        1 => Just(serde_json::Value::Null),
        1 => any::<bool>().prop_map(serde_json::Value::Bool),
    ];
    leaf.prop_recursive(2, 12, 4, move |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..4).prop_map(serde_json::Value::Array),
            proptest::collection::vec((select(keys.clone()), inner), 0..4)
                .prop_map(|kv| serde_json::Value::Object(kv.into_iter().collect())),
        ]
    })
}

/// The vocabulary of a TOML document plus the words its loaders know.
pub fn toml_vocabulary(root: &toml::Value, extra_words: &[&str]) -> (Vec<String>, Vec<String>) {
    let (keys, mut words) = vocabulary(root, |v| v.as_str().map(str::to_string));
    for w in extra_words {
        words.push(w.to_string());
    }
    (keys, words)
}

/// Structure-aware TOML edits of `text` (up to `max` per case) and the edited text.
pub fn toml_mutations(
    text: &str,
    extra_words: &[&str],
    extra_keys: &[&str],
    max: usize,
) -> impl Strategy<Value = String> {
    let root = toml::Value::Table(text.parse().expect("a valid built-in TOML file"));
    let (mut keys, words) = toml_vocabulary(&root, extra_words);
    keys.extend(extra_keys.iter().map(|k| k.to_string()));
    tree_ops(keys.clone(), toml_value(words, keys), max).prop_map(move |ops| {
        let mut doc = root.clone();
        apply_tree_ops(&mut doc, &ops);
        match &doc {
            toml::Value::Table(t) => toml_text(t),
            _ => String::new(),
        }
    })
}

// ---------------------------------------------------------------------------------------------
// A small TOML writer (the workspace's `toml` has no serializer feature)
// ---------------------------------------------------------------------------------------------

/// A TOML document for `t` as people write it: top-level values first, then each top-level
/// table under a `[name]` header and each array of tables as `[[name]]` blocks; deeper
/// values inline.
pub fn toml_text(t: &toml::Table) -> String {
    let line = |k: &str, v: &toml::Value, out: &mut String| {
        out.push_str(&toml_key(k));
        out.push_str(" = ");
        toml_value_text(v, out);
        out.push('\n');
    };
    let tables = |v: &toml::Value| match v {
        toml::Value::Array(a) if !a.is_empty() && a.iter().all(toml::Value::is_table) => Some(a.clone()),
        _ => None,
    };
    let mut out = String::new();
    for (k, v) in t.iter().filter(|(_, v)| !v.is_table() && tables(v).is_none()) {
        line(k, v, &mut out);
    }
    for (k, v) in t {
        if let toml::Value::Table(inner) = v {
            out.push_str(&format!("\n[{}]\n", toml_key(k)));
            for (k2, v2) in inner {
                line(k2, v2, &mut out);
            }
        } else if let Some(list) = tables(v) {
            for entry in list {
                out.push_str(&format!("\n[[{}]]\n", toml_key(k)));
                for (k2, v2) in entry.as_table().into_iter().flatten() {
                    line(k2, v2, &mut out);
                }
            }
        }
    }
    out
}

/// A TOML key: bare when it can be, else quoted.
pub fn toml_key(k: &str) -> String {
    if !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
        k.to_string()
    } else {
        toml_string(k)
    }
}

/// A TOML basic string.
pub fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 || c == '\u{7f}' => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn toml_value_text(v: &toml::Value, out: &mut String) {
    match v {
        toml::Value::String(s) => out.push_str(&toml_string(s)),
        toml::Value::Integer(i) => out.push_str(&i.to_string()),
        toml::Value::Float(f) if f.is_nan() => out.push_str("nan"),
        toml::Value::Float(f) if f.is_infinite() => out.push_str(if *f > 0.0 { "inf" } else { "-inf" }),
        toml::Value::Float(f) => {
            let s = format!("{f:?}");
            out.push_str(&s);
        }
        toml::Value::Boolean(b) => out.push_str(&b.to_string()),
        toml::Value::Datetime(d) => out.push_str(&d.to_string()),
        toml::Value::Array(a) => {
            out.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                toml_value_text(x, out);
            }
            out.push(']');
        }
        toml::Value::Table(t) => {
            out.push('{');
            for (i, (k, x)) in t.iter().enumerate() {
                out.push_str(if i > 0 { ", " } else { " " });
                out.push_str(&toml_key(k));
                out.push_str(" = ");
                toml_value_text(x, out);
            }
            out.push_str(if t.is_empty() { "}" } else { " }" });
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Raw mutations: of the valid text, and arbitrary bytes
// ---------------------------------------------------------------------------------------------

/// One raw edit of a text's bytes; positions are taken modulo the length.
#[derive(Debug, Clone)]
pub enum TextOp {
    /// Delete up to `n` bytes from a position.
    Delete(usize, u8),
    /// Insert bytes at a position.
    Insert(usize, Vec<u8>),
    /// Insert a token of the format at a position.
    Token(usize, String),
    /// Duplicate a line.
    DupLine(usize),
    /// Delete a line.
    DropLine(usize),
    /// Exchange two lines.
    SwapLines(usize, usize),
    /// Replace one byte.
    Byte(usize, u8),
    /// Cut the text at a position.
    Truncate(usize),
}

/// Apply raw edits to `text`'s bytes.
pub fn apply_text_ops(text: &str, ops: &[TextOp]) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    for op in ops {
        let at = |i: usize, len: usize| if len == 0 { 0 } else { i % (len + 1) };
        match op {
            TextOp::Delete(i, n) => {
                let s = at(*i, b.len());
                let e = (s + *n as usize).min(b.len());
                b.drain(s..e);
            }
            TextOp::Insert(i, x) => {
                let s = at(*i, b.len());
                b.splice(s..s, x.iter().copied());
            }
            TextOp::Token(i, t) => {
                let s = at(*i, b.len());
                b.splice(s..s, t.bytes());
            }
            TextOp::Byte(i, x) => {
                if !b.is_empty() {
                    let s = i % b.len();
                    b[s] = *x;
                }
            }
            TextOp::Truncate(i) => {
                let s = at(*i, b.len());
                b.truncate(s);
            }
            TextOp::DupLine(i) | TextOp::DropLine(i) | TextOp::SwapLines(i, _) => {
                let mut lines: Vec<Vec<u8>> = b.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
                let n = lines.len();
                let k = i % n;
                match op {
                    TextOp::DupLine(_) => {
                        let l = lines[k].clone();
                        lines.insert(k, l);
                    }
                    TextOp::DropLine(_) => {
                        lines.remove(k);
                    }
                    TextOp::SwapLines(_, j) => lines.swap(k, j % n),
                    _ => unreachable!(),
                }
                b = lines.join(&b'\n');
            }
        }
    }
    b
}

/// Raw inputs: `text` under up to six byte, token and line edits, or arbitrary bytes, or the
/// text with arbitrary bytes spliced in; as bytes (loaders taking `&str` get them lossily).
pub fn raw_mutations(text: &str, tokens: &[&str]) -> impl Strategy<Value = Vec<u8>> {
    let text = text.to_string();
    let mut toks: Vec<String> = tokens.iter().map(|s| s.to_string()).collect();
    toks.extend(
        [
            "\n", "\"", "'", "=", ",", "[", "]", "{", "}", "#", "\\", "\0", "é", "\u{feff}", " ",
        ]
        .map(String::from),
    );
    let op = prop_oneof![
        3 => (any::<usize>(), any::<u8>()).prop_map(|(i, n)| TextOp::Delete(i, n % 16)),
        2 => (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..8)).prop_map(|(i, x)| TextOp::Insert(i, x)),
        4 => (any::<usize>(), select(toks)).prop_map(|(i, t)| TextOp::Token(i, t)),
        2 => any::<usize>().prop_map(TextOp::DupLine),
        2 => any::<usize>().prop_map(TextOp::DropLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(i, j)| TextOp::SwapLines(i, j)),
        3 => (any::<usize>(), any::<u8>()).prop_map(|(i, x)| TextOp::Byte(i, x)),
        1 => any::<usize>().prop_map(TextOp::Truncate),
    ];
    let edited = proptest::collection::vec(op, 1..6).prop_map(move |ops| apply_text_ops(&text, &ops));
    prop_oneof![
        6 => edited,
        2 => proptest::collection::vec(any::<u8>(), 0..256),
        1 => "\\PC{0,200}".prop_map(String::into_bytes),
    ]
}

/// Bytes as the text a loader taking `&str` would get.
pub fn lossy(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

// ---------------------------------------------------------------------------------------------
// Self-tests of the machinery (a fuzz test whose mutations did nothing would prove nothing)
// ---------------------------------------------------------------------------------------------

/// The TOML writer writes what the reader reads back, and edits change the document.
pub fn self_test_toml(text: &str) {
    let t: toml::Table = text.parse().expect("valid TOML");
    let back: toml::Table = toml_text(&t).parse().expect("the writer writes TOML");
    assert_eq!(t, back, "the TOML writer round-trips");
    let mut doc = toml::Value::Table(t.clone());
    apply_tree_ops(&mut doc, &[TreeOp::Delete(0)]);
    assert_ne!(doc, toml::Value::Table(t), "a delete changes the document");
    assert!(debug_has_nonfinite("Foo { x: NaN }") && debug_has_nonfinite("[1.0, -inf]"));
    assert!(!debug_has_nonfinite("Foo { name: \"inf NaN\\\" inf\", inflate: 1.0 }"));
    assert_eq!(
        key_segments("actuator[2].transmission.radius"),
        vec![
            Seg::Key("actuator".into()),
            Seg::Idx(2),
            Seg::Key("transmission".into()),
            Seg::Key("radius".into())
        ]
    );
}
