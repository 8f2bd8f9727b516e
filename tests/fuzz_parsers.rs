//! Fuzzing the scene parser, the EXR reader and the lens-file reader (issue 22 B) by seeded
//! structure-aware mutation of the repository's own inputs (`tests/fuzz_common`): every scene in
//! `data/scenes/` (both formats), small EXRs as camsim, Mitsuba-style and f16 writers make them,
//! and the lens files of `data/lenses/`. 0 panics, and
//! an EXR header that declares more than `MAX_EXR_SAMPLES` is refused before any pixel memory
//! is allocated.

mod fuzz_common;
#[path = "fuzz_common/lens_steps.rs"]
mod lens_steps;
use fuzz_common::{Tally, execs, mutate_bytes, mutate_json, rng};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn scene_corpus() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes");
    let mut v = Vec::new();
    for dir in [root.clone(), root.join("bench")] {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "json") {
                v.push((
                    p.display().to_string(),
                    std::fs::read_to_string(&p).unwrap(),
                ));
            }
        }
    }
    v.sort();
    assert!(v.len() >= 30, "{} scenes", v.len());
    v
}

/// Parse, validate and (when valid) convert to the oracle's layered class: every step a scene
/// file goes through before a command computes anything.
fn parse_scene(text: &str) -> Result<(), String> {
    let scene = camsim::scene::Scene::from_json_str(text).map_err(|e| e.to_string())?;
    let _ = camsim::oracle::convert::layered_from_scene(&scene).map_err(|e| e.to_string());
    Ok(())
}

#[test]
fn mutated_scene_files_never_panic_the_parser() {
    let corpus = scene_corpus();
    let trees: Vec<serde_json::Value> = corpus
        .iter()
        .map(|(_, t)| serde_json::from_str(t).unwrap())
        .collect();
    let mut r = rng("scene");
    let mut tally = Tally::default();
    let start = Instant::now();
    for k in 0..execs(20_000) {
        let i = (k as usize) % corpus.len();
        let text = if k % 4 == 3 {
            let bytes = mutate_bytes(corpus[i].1.as_bytes(), &mut r);
            String::from_utf8_lossy(&bytes).into_owned()
        } else {
            mutate_json(&trees[i], &mut r).to_string()
        };
        tally.run(
            || format!("mutant {k} of {}:\n{text}", corpus[i].0),
            || parse_scene(&text),
        );
    }
    tally.finish("scene", start.elapsed().as_secs_f64());
    // Power: the mutations reach past the JSON syntax into the validator's range checks.
    assert!(
        tally.accepted > 0 && tally.distinct_errors.len() > 50,
        "{tally:?}"
    );
}

fn exr_corpus(dir: &Path) -> Vec<(String, Vec<u8>)> {
    use camsim::io::{ExrHeader, SampleType, write_exr_channels_as};
    let (w, h) = (8usize, 5usize);
    let plane = |s: f32| (0..w * h).map(|i| s * i as f32).collect::<Vec<f32>>();
    let mut v = Vec::new();
    let sets: [(&str, Vec<&str>, SampleType); 3] = [
        (
            "camsim",
            vec!["R", "G", "B", "Z", "forward.u", "forward.v", "coc.px"],
            SampleType::F32,
        ),
        ("mitsuba", vec!["R", "G", "B", "A"], SampleType::F32),
        ("half", vec!["R", "G", "B"], SampleType::F16),
    ];
    for (name, channels, ty) in sets {
        let p = dir.join(format!("{name}.exr"));
        let planes = channels
            .iter()
            .enumerate()
            .map(|(k, c)| (*c, plane(k as f32 + 0.5)))
            .collect();
        write_exr_channels_as(&p, w, h, planes, &ExrHeader::default(), ty).unwrap();
        v.push((name.to_owned(), std::fs::read(&p).unwrap()));
    }
    v
}

fn fresh_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("camsim-fuzz-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Read an EXR, then look up its colour channels: what every reading command does first.
fn read_as_a_command_does(path: &Path) -> Result<(), String> {
    let img = camsim::io::read_exr(path).map_err(|e| e.to_string())?;
    let _ = img.rgb(["R", "G", "B"]);
    Ok(())
}

/// The byte offset of the `dataWindow` box (x_min, y_min, x_max, y_max as i32) in a header.
fn data_window_at(bytes: &[u8], name: &str) -> usize {
    let key = b"dataWindow\0box2i\0";
    bytes.windows(key.len()).position(|w| w == key).expect(name) + key.len() + 4
}

#[test]
fn mutated_exr_files_never_panic_the_reader() {
    let dir = fresh_dir("exr");
    let corpus = exr_corpus(&dir);
    let path = dir.join("mutant.exr");
    let mut r = rng("exr");
    let mut tally = Tally::default();
    let start = Instant::now();
    for k in 0..execs(2_000) {
        let i = (k as usize) % corpus.len();
        let bytes = mutate_bytes(&corpus[i].1, &mut r);
        std::fs::write(&path, &bytes).unwrap();
        tally.run(
            || {
                format!(
                    "mutant {k} of {}: {} bytes {:02x?}",
                    corpus[i].0,
                    bytes.len(),
                    &bytes
                )
            },
            || read_as_a_command_does(&path),
        );
    }
    tally.finish("exr", start.elapsed().as_secs_f64());
    assert!(tally.accepted > 0 && tally.rejected > 0, "{tally:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// The `dataWindow` of a valid file patched to (2³⁰ − 2)² px (the largest window the exr crate accepts): refused naming the
/// budget, from the header alone. Without the check the reader tries to allocate 2⁶⁰ samples.
#[test]
fn an_exr_header_over_the_sample_budget_is_refused_before_allocating() {
    let dir = fresh_dir("exr-huge");
    let (name, mut bytes) = exr_corpus(&dir).remove(1);
    let at = data_window_at(&bytes, &name);
    for (k, v) in [0i32, 0, (1 << 30) - 3, (1 << 30) - 3]
        .into_iter()
        .enumerate()
    {
        bytes[at + 4 * k..at + 4 * k + 4].copy_from_slice(&v.to_le_bytes());
    }
    let path = dir.join("huge.exr");
    std::fs::write(&path, &bytes).unwrap();
    let err = camsim::io::read_exr(&path).unwrap_err().to_string();
    assert!(
        err.contains("MAX_EXR_SAMPLES") && err.contains("1073741822 x 1073741822"),
        "{err}"
    );
    // Twin: the unpatched file reads.
    std::fs::write(&path, &exr_corpus(&dir)[1].1).unwrap();
    assert!(camsim::io::read_exr(&path).is_ok());
    std::fs::remove_dir_all(dir).unwrap();
}

fn afl_corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    fuzz_common::afl_corpus(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fuzz_corpus")
            .join(target),
    )
}

/// Every input of the committed AFL++ scene corpus parses or is refused with a message.
#[test]
fn the_afl_scene_corpus_replays_without_a_panic() {
    let corpus = afl_corpus("scene");
    let mut tally = Tally::default();
    let start = Instant::now();
    for (name, bytes) in &corpus {
        let text = String::from_utf8_lossy(bytes);
        tally.run(|| name.clone(), || parse_scene(&text));
    }
    tally.finish("afl-scene-corpus", start.elapsed().as_secs_f64());
    // Power: coverage-guided inputs reach both sides of the validator.
    assert!(tally.accepted > 0 && tally.rejected > 0, "{tally:?}");
}

/// Every input of the committed AFL++ EXR corpus reads or is refused with a message.
#[test]
fn the_afl_exr_corpus_replays_without_a_panic() {
    let corpus = afl_corpus("exr");
    let dir = fresh_dir("exr-afl");
    let path = dir.join("input.exr");
    let mut tally = Tally::default();
    let start = Instant::now();
    for (name, bytes) in &corpus {
        std::fs::write(&path, bytes).unwrap();
        tally.run(|| name.clone(), || read_as_a_command_does(&path));
    }
    tally.finish("afl-exr-corpus", start.elapsed().as_secs_f64());
    assert!(tally.accepted > 0 && tally.rejected > 0, "{tally:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// Found by AFL++ (validation/fuzz/results.md): a few hundred bytes whose header declares
/// 16777224 × 5 px, under the sample budget, made the decoder allocate ~400 MB and work for
/// seconds before failing. Refused from the header and the file size alone.
#[test]
fn a_small_exr_declaring_a_huge_image_is_refused_before_decoding() {
    let dir = fresh_dir("exr-ratio");
    let (name, mut bytes) = exr_corpus(&dir).remove(2);
    let at = data_window_at(&bytes, &name);
    bytes[at + 8..at + 12].copy_from_slice(&16_777_223i32.to_le_bytes());
    let path = dir.join("ratio.exr");
    std::fs::write(&path, &bytes).unwrap();
    let err = camsim::io::read_exr(&path).unwrap_err().to_string();
    assert!(
        err.contains("16777224 x 5 px") && err.contains("truncated or its header is corrupt"),
        "{err}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

fn lens_corpus() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/lenses");
    let mut v: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    assert!(v.len() >= 4, "{} lens files", v.len());
    v
}

/// Tokens that break a lens row: signs, zeros, extremes, non-numbers, a stop where none was.
const HOSTILE_LENS_TOKENS: [&str; 14] = [
    "0", "-0", "-1", "1e308", "-1e308", "5e-324", "NaN", "inf", "", "x", "1.0", "0.5", "#", "1e-9",
];

/// One to three row-level mutations: a token replaced by a hostile one, a row deleted, a row
/// repeated up to 200 times (many interfaces), or a token added or dropped.
fn mutate_lens(text: &str, r: &mut camsim::sampling::rng::CamsimRng) -> String {
    use rand::RngExt;
    let mut rows: Vec<Vec<String>> = text
        .lines()
        .map(|l| l.split_whitespace().map(str::to_owned).collect())
        .collect();
    for _ in 0..r.random_range(1..4) {
        if rows.is_empty() {
            rows.push(vec!["0".into()]);
        }
        let i = r.random_range(0..rows.len());
        let hostile = HOSTILE_LENS_TOKENS[r.random_range(0..HOSTILE_LENS_TOKENS.len())].to_owned();
        match r.random_range(0..6) {
            0 => {
                rows.remove(i);
            }
            1 => {
                let row = rows[i].clone();
                let n = r.random_range(1..200);
                rows.splice(i..i, std::iter::repeat_n(row, n));
            }
            2 => rows[i].push(hostile),
            3 => {
                rows[i].pop();
            }
            _ if rows[i].is_empty() => rows[i].push(hostile),
            _ => {
                let j = r.random_range(0..rows[i].len());
                rows[i][j] = hostile;
            }
        }
    }
    rows.iter().map(|row| row.join(" ") + "\n").collect()
}

#[test]
fn mutated_lens_files_never_panic_the_reader() {
    let corpus = lens_corpus();
    let mut r = rng("lens");
    let mut tally = Tally::default();
    let start = Instant::now();
    for k in 0..execs(4_000) {
        let i = (k as usize) % corpus.len();
        let text = if k % 4 == 3 {
            String::from_utf8_lossy(&mutate_bytes(corpus[i].1.as_bytes(), &mut r)).into_owned()
        } else {
            mutate_lens(&corpus[i].1, &mut r)
        };
        tally.run(
            || format!("mutant {k} of {}:\n{text}", corpus[i].0),
            || lens_steps::read_lens_as_a_command_does(&text),
        );
    }
    tally.finish("lens", start.elapsed().as_secs_f64());
    // Power: mutants reach the row checks past the number parser, and some still make a lens.
    assert!(
        tally.accepted > 0 && tally.distinct_errors.len() > 20,
        "{tally:?}"
    );
}

/// Every lens file of the committed corpus (`tests/fuzz_corpus/lens/`: the seeds of
/// `data/lenses/`, hand-made hostile files, and what `validation/fuzz/afl.sh lens` keeps) is read
/// or refused with a message.
#[test]
fn the_lens_corpus_replays_without_a_panic() {
    let corpus = afl_corpus("lens");
    let mut tally = Tally::default();
    let start = Instant::now();
    for (name, bytes) in &corpus {
        let text = String::from_utf8_lossy(bytes);
        tally.run(
            || name.clone(),
            || lens_steps::read_lens_as_a_command_does(&text),
        );
    }
    tally.finish("lens-corpus", start.elapsed().as_secs_f64());
    assert!(tally.accepted >= 4 && tally.rejected >= 8, "{tally:?}");
}
