//! Seeded, structure-aware mutation fuzzing without a nightly toolchain (issue 22 B): valid
//! inputs from the repository (the corpus) are mutated as JSON trees (a leaf replaced by a
//! hostile value, a key deleted, an array blown up) or as bytes (flips, truncation, splices),
//! and each mutant is fed to a parser under `catch_unwind`. The requirement is 0 panics; every
//! rejection must carry a non-empty message. `CAMSIM_FUZZ_EXECS` scales a run up (the long
//! campaign in `validation/fuzz/`); the CI default keeps each target to about a second.
#![allow(dead_code)]

use camsim::sampling::rng::{CamsimRng, keyed_rng};
use rand::{Rng, RngExt};
use serde_json::{Value, json};
use std::collections::BTreeSet;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Executions for a target: `CAMSIM_FUZZ_EXECS` if set, else `default`.
pub fn execs(default: u64) -> u64 {
    std::env::var("CAMSIM_FUZZ_EXECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The seeded generator of target `name` (portable PCG, so a failure replays exactly).
pub fn rng(name: &str) -> CamsimRng {
    keyed_rng(camsim::sampling::rng::hash_str(name), &[22])
}

/// Values that break parsers and validators: signs, zeros, extremes, wrong types.
fn hostile(rng: &mut CamsimRng) -> Value {
    let pick = [
        json!(0),
        json!(-1),
        json!(1e308),
        json!(-1e308),
        json!(5e-324),
        json!(u64::MAX),
        json!(i64::MIN),
        json!(4_294_967_296u64),
        json!(16385),
        json!(0.5),
        json!(null),
        json!(""),
        json!("NaN"),
        json!("inf"),
        json!([]),
        json!({}),
        json!([1e308, -1e308, 0]),
        json!([0, 0, 0]),
        json!(true),
        json!("x".repeat(300)),
    ];
    pick[rng.random_range(0..pick.len())].clone()
}

/// A path to a random node of `v` (object keys and array indices), root excluded.
fn random_node_path(v: &Value, rng: &mut CamsimRng) -> Vec<PathStep> {
    let mut path = Vec::new();
    let mut node = v;
    loop {
        let children: Vec<PathStep> = match node {
            Value::Object(m) => m.keys().cloned().map(PathStep::Key).collect(),
            Value::Array(a) => (0..a.len()).map(PathStep::Index).collect(),
            _ => Vec::new(),
        };
        // Stop at a leaf, or at an inner node with probability 1/4 (whole sub-objects mutate too).
        if children.is_empty() || (!path.is_empty() && rng.random_range(0..4) == 0) {
            return path;
        }
        let step = children[rng.random_range(0..children.len())].clone();
        node = step.get(node);
        path.push(step);
    }
}

#[derive(Clone)]
enum PathStep {
    Key(String),
    Index(usize),
}

impl PathStep {
    fn get<'a>(&self, v: &'a Value) -> &'a Value {
        match self {
            Self::Key(k) => &v[k.as_str()],
            Self::Index(i) => &v[*i],
        }
    }
    fn get_mut<'a>(&self, v: &'a mut Value) -> &'a mut Value {
        match self {
            Self::Key(k) => &mut v[k.as_str()],
            Self::Index(i) => &mut v[*i],
        }
    }
}

/// One to three tree mutations of `v`.
pub fn mutate_json(v: &Value, rng: &mut CamsimRng) -> Value {
    let mut v = v.clone();
    for _ in 0..rng.random_range(1..4) {
        let path = random_node_path(&v, rng);
        let Some((last, parent_path)) = path.split_last() else {
            continue;
        };
        let mut parent = &mut v;
        for step in parent_path {
            parent = step.get_mut(parent);
        }
        match rng.random_range(0..5) {
            0 => match (parent, last) {
                (Value::Object(m), PathStep::Key(k)) => {
                    m.remove(k);
                }
                (Value::Array(a), PathStep::Index(i)) => {
                    a.remove(*i);
                }
                _ => {}
            },
            1 => {
                // Blow up an array (many objects, many keyframes): the size limits must hold.
                let node = last.get_mut(parent);
                if let Value::Array(a) = node
                    && let Some(first) = a.first().cloned()
                {
                    a.extend(std::iter::repeat_n(first, 200));
                }
            }
            2 => {
                // Duplicate a sibling's value under this key (types swap between fields).
                let node = last.get_mut(parent);
                *node = hostile(rng);
            }
            _ => *last.get_mut(parent) = hostile(rng),
        }
    }
    v
}

/// One to four byte mutations of `bytes`: flips, random bytes, truncation, splices of a copy.
pub fn mutate_bytes(bytes: &[u8], rng: &mut CamsimRng) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for _ in 0..rng.random_range(1..5) {
        if b.is_empty() {
            b.push(0);
        }
        let k = rng.random_range(0..b.len());
        match rng.random_range(0..6) {
            0 => b[k] ^= 1 << rng.random_range(0..8),
            1 => b[k] = rng.next_u64() as u8,
            2 => b.truncate(k),
            3 => {
                // An "interesting" 32-bit value over a header integer.
                let v: u32 = [0, 1, 0x7fff_ffff, 0xffff_ffff, 0x8000_0000, 0x0100_0000]
                    [rng.random_range(0..6)];
                let end = (k + 4).min(b.len());
                b[k..end].copy_from_slice(&v.to_le_bytes()[..end - k]);
            }
            4 => {
                let from = rng.random_range(0..b.len());
                let len = rng.random_range(0..64).min(b.len() - from);
                let chunk = b[from..from + len].to_vec();
                b.splice(k..k, chunk);
            }
            _ => b.insert(k, rng.next_u64() as u8),
        }
    }
    b
}

/// The tally of one target's run.
#[derive(Debug, Default)]
pub struct Tally {
    pub execs: u64,
    pub accepted: u64,
    pub rejected: u64,
    /// Distinct rejection messages with digits masked: a coarse stand-in for coverage.
    pub distinct_errors: BTreeSet<String>,
    pub panics: Vec<String>,
}

impl Tally {
    /// Run `parse` on one mutant: a panic is recorded with `describe()` (how to replay it).
    pub fn run(
        &mut self,
        describe: impl Fn() -> String,
        parse: impl FnOnce() -> Result<(), String>,
    ) {
        self.execs += 1;
        match catch_unwind(AssertUnwindSafe(parse)) {
            Ok(Ok(())) => self.accepted += 1,
            Ok(Err(message)) => {
                self.rejected += 1;
                if message.trim().is_empty() {
                    self.panics
                        .push(format!("empty error message: {}", describe()));
                }
                if self.distinct_errors.len() < 100_000 {
                    let masked: String = message
                        .chars()
                        .map(|c| if c.is_ascii_digit() { '#' } else { c })
                        .take(120)
                        .collect();
                    self.distinct_errors.insert(masked);
                }
            }
            Err(_) => self.panics.push(describe()),
        }
    }

    /// Print the statistics line the campaign script collects, then assert 0 panics.
    pub fn finish(&self, target: &str, seconds: f64) {
        println!(
            "fuzz {target}: {} execs in {seconds:.1} s ({:.0}/s), {} accepted, {} rejected, {} distinct messages, {} panics",
            self.execs,
            self.execs as f64 / seconds.max(1e-9),
            self.accepted,
            self.rejected,
            self.distinct_errors.len(),
            self.panics.len()
        );
        assert!(
            self.panics.is_empty(),
            "{target}: {} panics, first: {}",
            self.panics.len(),
            self.panics[0]
        );
    }
}

/// The files of an AFL++ corpus (`tests/fuzz_corpus/<target>/`, minimised by
/// `validation/fuzz/afl.sh`): the inputs coverage-guided fuzzing found to reach new code. The
/// replay tests run each one through the same steps as the mutation targets.
pub fn afl_corpus(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}
