//! Fuzzing the dataset spec (issue 22 B): every spec in `data/datasets/` mutated as a JSON tree
//! and as bytes (the root's `tests/fuzz_common`), then parsed, planned, and its first and last items
//! planned, as `camsim dataset plan|build` does before building. 0 panics.

#[path = "../../../tests/fuzz_common/mod.rs"]
mod fuzz_common;
use camsim_lab::dataset::plan::Planner;
use camsim_lab::dataset::spec::DatasetSpec;
use fuzz_common::{Tally, execs, mutate_bytes, mutate_json, rng};
use std::path::Path;
use std::time::Instant;

fn plan(text: &str, dir: &Path) -> Result<(), String> {
    let spec = DatasetSpec::from_json_str(text, dir).map_err(|e| e.to_string())?;
    let planner = Planner::new(spec).map_err(|e| e.to_string())?;
    let n = planner.item_count();
    for i in [0, n.saturating_sub(1)] {
        planner.plan(i).map_err(|e| e.to_string())?;
    }
    Ok(())
}

#[test]
fn mutated_dataset_specs_never_panic_the_planner() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/datasets");
    let mut corpus: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    corpus.sort();
    assert!(corpus.len() >= 3);
    let trees: Vec<serde_json::Value> = corpus
        .iter()
        .map(|t| serde_json::from_str(t).unwrap())
        .collect();
    let mut r = rng("dataset-spec");
    let mut tally = Tally::default();
    let start = Instant::now();
    for k in 0..execs(3_000) {
        let i = (k as usize) % corpus.len();
        let text = if k % 4 == 3 {
            String::from_utf8_lossy(&mutate_bytes(corpus[i].as_bytes(), &mut r)).into_owned()
        } else {
            mutate_json(&trees[i], &mut r).to_string()
        };
        tally.run(|| format!("mutant {k}:\n{text}"), || plan(&text, &dir));
    }
    tally.finish("dataset-spec", start.elapsed().as_secs_f64());
    assert!(
        tally.accepted > 0 && tally.distinct_errors.len() > 20,
        "{tally:?}"
    );
}

/// Every input of the committed AFL++ dataset-spec corpus plans or is refused with a message.
#[test]
fn the_afl_dataset_spec_corpus_replays_without_a_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let corpus = fuzz_common::afl_corpus(&root.join("tests/fuzz_corpus/dataset_spec"));
    let dir = root.join("data/datasets");
    let mut tally = Tally::default();
    let start = Instant::now();
    for (name, bytes) in &corpus {
        let text = String::from_utf8_lossy(bytes);
        tally.run(|| name.clone(), || plan(&text, &dir));
    }
    tally.finish("afl-dataset-spec-corpus", start.elapsed().as_secs_f64());
    assert!(tally.accepted > 0 && tally.rejected > 0, "{tally:?}");
}
