//! Fuzzing the CLI argument surface in process (issue 22 B). Every leaf subcommand of the clap
//! definition starts from a cheap valid command line ([`BASES`]); each execution applies one to
//! three mutations taken from the definition itself (a value replaced by a hostile one, a flag of
//! the subcommand added with a hostile or listed value, a token deleted), then parses and runs it
//! under `catch_unwind`. The requirement: 0 panics, and every refusal names one of the flags (or
//! the positional, or the path) the mutations touched. `CAMSIM_FUZZ_EXECS` scales a run up (the
//! long campaign, `validation/fuzz/run.sh`); a watchdog aborts with the command line if one
//! execution takes a CPU-minute (a hang).

use super::{CliError, command, dispatch, parse_from};
use camsim::sampling::rng::{hash_keys, hash_str};
use std::collections::BTreeSet;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A cheap valid command line for every leaf subcommand (`{D}` is the fixture folder, `{L}` a
/// lens file). A token written `=TOKEN` is pinned: never deleted or replaced (an optional input
/// whose absence means an expensive default, such as render's built-in demo scene). Leaves in
/// [`PARSE_ONLY`] are parsed but not run: their work is seconds to minutes by design.
const BASES: &[(&str, &str)] = &[
    (
        "coc",
        "--focal-length-mm 50 --f-number 2 --focus-distance-m 2 --depth-m 3",
    ),
    ("render", "={D}/ok.json --out {D}/r.exr --spp 1 --quiet"),
    ("bench", "{D}/ok.json --spp 1 --repeat 1"),
    ("scene", "--check {D}/ok.json"),
    ("poisson", "--n 16 --seed 1"),
    (
        "sample aperture",
        "--shape circle --method polar --n 16 --seed 1",
    ),
    ("sample shutter", "--curve box --n 16 --seed 1"),
    ("check-samples aperture", "{D}/ap.csv --shape circle"),
    (
        "check-samples shutter",
        "{D}/t.csv --curve box --open-s 0 --close-s 1",
    ),
    ("validate", "--suite default --quick --out {D}/v"),
    ("export", "pbrt {D}/ok.json --out {D}/m.pbrt"),
    ("oracle", "{D}/ok.json --out {D}/or.exr"),
    ("project", "{D}/ok.json --points-m 0,0,2"),
    ("check-image", "{D}/ok.json {D}/ok.exr --spp 1"),
    ("compare", "{D}/ok.exr {D}/ok.exr --spp-a 1 --spp-b 1"),
    ("dataset build", "{D}/spec.json --out {D}/ds --quiet"),
    ("dataset verify", "{D}/ds --quiet"),
    ("dataset merge", "{D}/ds --out {D}/ds2"),
    ("dataset plan", "{D}/spec.json"),
    ("hash eval", "--hash pcg --x 1 --y 2"),
    ("hash table", "--size reduced --out {D}/h"),
    ("hash stream", "--hash pcg --bytes 64"),
    ("grain", "{D}/ok.exr --out {D}/g.exr --model seed"),
    ("lens info", "{L}"),
    ("post dof", "{D}/ok.exr --out {D}/p.exr"),
    ("post motion", "{D}/ok.exr --out {D}/p.exr --method seed"),
    (
        "post accumulate",
        "--scene {D}/ok.json --out {D}/p.exr --passes 2",
    ),
    ("post taa", "--scene {D}/ok.json --out {D}/p.exr --frames 2"),
];

/// Leaves whose run is long by design (statistical suites, timing, hash batteries, an endless
/// byte stream): the fuzzer checks their parsing only.
const PARSE_ONLY: &[&str] = &["validate", "bench", "hash table", "hash stream"];

/// Values that break number parsers and range checks, and paths that are folders or missing.
const HOSTILE: &[&str] = &[
    "0",
    "-1",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "5e-324",
    "18446744073709551616",
    "4294967296",
    "2147483648",
    "16385",
    "",
    "x",
    "1,2,3",
    "0/0",
    "{D}",
    "{D}/missing.json",
    "{D}/ok.json",
];

/// One leaf of the clap tree: its words and the flags and positionals it accepts.
struct Leaf {
    words: String,
    flags: Vec<FlagDef>,
    positionals: Vec<String>,
}

struct FlagDef {
    long: String,
    takes_value: bool,
    listed: Vec<String>,
}

fn leaves(cmd: &clap::Command, prefix: &str, out: &mut Vec<Leaf>) {
    let subs: Vec<&clap::Command> = cmd
        .get_subcommands()
        .filter(|s| s.get_name() != "help")
        .collect();
    if subs.is_empty() {
        out.push(leaf(cmd, prefix));
    }
    for s in subs {
        let words = format!("{prefix} {}", s.get_name()).trim().to_owned();
        leaves(s, &words, out);
    }
}

fn leaf(cmd: &clap::Command, words: &str) -> Leaf {
    let mut flags = Vec::new();
    let mut positionals = Vec::new();
    for a in cmd.get_arguments() {
        if a.is_positional() {
            positionals.push(a.get_id().as_str().to_uppercase());
        } else if let Some(long) = a.get_long().filter(|l| *l != "help" && *l != "version") {
            flags.push(FlagDef {
                long: format!("--{long}"),
                takes_value: a.get_action().takes_values(),
                listed: a
                    .get_possible_values()
                    .iter()
                    .map(|v| v.get_name().to_owned())
                    .collect(),
            });
        }
    }
    Leaf {
        words: words.to_owned(),
        flags,
        positionals,
    }
}

/// The fixture folder: a tiny layered scene, its render, a dataset spec and its build, sample
/// files. Made by camsim itself, in process.
fn fixtures(dir: &Path) {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut scene: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("data/scenes/oracle_occlusion.json")).unwrap(),
    )
    .unwrap();
    scene["camera"]["resolution_px"] = serde_json::json!([8, 6]);
    scene["render"]["spp"] = serde_json::json!(1);
    // A circular aperture (every exporter takes it) and a shutter (`post taa` needs one).
    scene["camera"]["aperture"] = serde_json::json!({"shape": "circle"});
    scene["camera"]["shutter"] = serde_json::json!({"open_s": 0, "close_s": 0.01});
    std::fs::write(dir.join("ok.json"), scene.to_string()).unwrap();
    let spec = serde_json::json!({"format_version": 1, "seed": 1, "items": 2,
        "base_scene": scene, "outputs": {"render": true}});
    std::fs::write(dir.join("spec.json"), spec.to_string()).unwrap();
    let points: String = (0..64)
        .map(|k| {
            let (r, a) = ((f64::from(k) + 0.5) / 64.0, f64::from(k) * 2.399_963);
            format!("{},{}\n", r.sqrt() * a.cos(), r.sqrt() * a.sin())
        })
        .collect();
    std::fs::write(dir.join("ap.csv"), format!("x,y\n{points}")).unwrap();
    let times: String = (0..64)
        .map(|k| format!("{}\n", (f64::from(k) + 0.5) / 64.0))
        .collect();
    std::fs::write(dir.join("t.csv"), format!("t\n{times}")).unwrap();
    let d = dir.display().to_string();
    for line in [
        format!("camsim render {d}/ok.json --out {d}/ok.exr --quiet"),
        format!("camsim dataset build {d}/spec.json --out {d}/ds --quiet"),
    ] {
        let cli = parse_from(line.split_whitespace()).unwrap();
        assert_eq!(dispatch(cli).unwrap(), 0, "{line}");
    }
}

/// A command line as tokens; `pinned[i]` tokens are never deleted or replaced.
struct Argv {
    tokens: Vec<String>,
    pinned: Vec<bool>,
}

fn argv(words: &str, base: &str, dir: &Path, lens: &Path) -> Argv {
    let expand = |t: &str| {
        t.replace("{D}", &dir.display().to_string())
            .replace("{L}", &lens.display().to_string())
    };
    let mut a = Argv {
        tokens: vec!["camsim".into()],
        pinned: vec![true],
    };
    for w in words.split_whitespace() {
        a.tokens.push(w.into());
        a.pinned.push(true);
    }
    for t in base.split_whitespace() {
        let pinned = t.starts_with('=');
        a.tokens.push(expand(t.trim_start_matches('=')));
        a.pinned.push(pinned);
    }
    a
}

/// Seeded choices: the `j`-th draw of execution `k`, in `0..n` (camsim's portable hash).
struct Draw {
    seed: u64,
    k: u64,
    j: u64,
}

impl Draw {
    fn below(&mut self, n: usize) -> usize {
        self.j += 1;
        (hash_keys(self.seed, &[self.k, self.j]) % n.max(1) as u64) as usize
    }
}

/// Apply one to three mutations; returns what a refusal may name (flags, positionals, paths).
fn mutate(a: &mut Argv, leaf: &Leaf, dir: &Path, d: &mut Draw) -> BTreeSet<String> {
    let hostile =
        |d: &mut Draw| HOSTILE[d.below(HOSTILE.len())].replace("{D}", &dir.display().to_string());
    let mut named = BTreeSet::new();
    for _ in 0..1 + d.below(3) {
        let free: Vec<usize> = (0..a.tokens.len()).filter(|&i| !a.pinned[i]).collect();
        match d.below(4) {
            0 | 1 if !free.is_empty() => {
                let i = free[d.below(free.len())];
                let flag = leaf.flags.iter().find(|f| f.long == a.tokens[i - 1]);
                let value = match flag {
                    Some(f) if !f.listed.is_empty() && d.below(2) == 0 => {
                        f.listed[d.below(f.listed.len())].clone()
                    }
                    _ => hostile(d),
                };
                if let Some(f) = flag {
                    named.insert(f.long.clone());
                }
                // A positional, or a flag's name replaced by a value: the error may quote it.
                named.insert(value.clone());
                note(&mut named, &a.tokens[i], leaf);
                note(&mut named, &value, leaf);
                a.tokens[i] = value;
            }
            2 if !free.is_empty() => {
                let i = free[d.below(free.len())];
                note(&mut named, &a.tokens[i], leaf);
                if a.tokens[i - 1].starts_with("--") {
                    named.insert(a.tokens[i - 1].clone());
                }
                // A flag deleted leaves its value behind, which clap then quotes.
                if let Some(next) = a.tokens.get(i + 1) {
                    named.insert(next.clone());
                }
                a.tokens.remove(i);
                a.pinned.remove(i);
            }
            _ if !leaf.flags.is_empty() => {
                let f = &leaf.flags[d.below(leaf.flags.len())];
                named.insert(f.long.clone());
                a.tokens.push(f.long.clone());
                a.pinned.push(false);
                if f.takes_value {
                    let v = if !f.listed.is_empty() && d.below(2) == 0 {
                        f.listed[d.below(f.listed.len())].clone()
                    } else {
                        hostile(d)
                    };
                    note(&mut named, &v, leaf);
                    named.insert(v.clone());
                    a.tokens.push(v);
                    a.pinned.push(false);
                }
            }
            _ => {}
        }
    }
    named
}

/// What an error may name for a touched token: the flag itself, a path, or (for a value that
/// may sit in a positional slot) every positional of the leaf.
fn note(named: &mut BTreeSet<String>, token: &str, leaf: &Leaf) {
    if token.starts_with("--") {
        named.insert(token.to_owned());
    } else {
        if token.contains('/') {
            named.insert(token.to_owned());
        }
        named.extend(leaf.positionals.iter().cloned());
    }
}

/// Whether a refusal names what the mutations touched: a flag, a positional, a quoted token.
fn names_one_of(msg: &str, named: &BTreeSet<String>) -> bool {
    named.iter().any(|n| {
        if n.starts_with("--") || n.chars().all(|c| c.is_ascii_uppercase() || c == '_') {
            msg.contains(n.as_str())
        } else {
            // A value: quoted by clap (`-inf` as the short flags `'-i'`...), or leading a message
            // about a file (`PATH: ...`, `PATH exists and ...`).
            (1..=n.len()).filter(|&k| n.is_char_boundary(k)).any(|k| {
                let p = &n[..k];
                (k == n.len() || k >= 2) && msg.contains(&format!("'{p}'"))
            }) || msg.contains(&format!("`{n}`"))
                || msg.contains(&format!("{n}:"))
                || msg.starts_with(&format!("{n} "))
        }
    })
}

#[derive(Debug, Default)]
struct Tally {
    execs: u64,
    ran_ok: u64,
    refused: u64,
    distinct: BTreeSet<String>,
    panics: Vec<String>,
    /// Refusals that name another flag of the subcommand than the mutated ones.
    named_other: u64,
    unnamed: Vec<String>,
}

/// Parse and (unless the leaf is parse-only) run one command line under `catch_unwind`.
fn execute(tokens: &[String], parse_only: bool) -> std::thread::Result<Result<i32, String>> {
    catch_unwind(AssertUnwindSafe(|| {
        let cli = parse_from(tokens).map_err(|e| e.to_string())?;
        if parse_only {
            return Ok(0);
        }
        dispatch(cli).map_err(|e: CliError| e.to_string())
    }))
}

/// This process's CPU time, seconds (`/proc/self/stat`; 0 where there is no procfs). A hang is
/// judged by CPU time, not wall time: a campaign at `nice 19` on a loaded machine may wait for
/// minutes between time slices.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    let after_name = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let ticks: Vec<f64> = after_name
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|t| t.parse().ok())
        .collect();
    ticks.iter().sum::<f64>() / 100.0
}

/// Aborts the test, printing the command line, when one execution has used more than `limit`
/// CPU-seconds (or ten times that in wall time).
fn watchdog(current: Arc<Mutex<(Instant, f64, String)>>, limit: f64) {
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_secs(1));
            let (since, cpu_at_start, line) = current.lock().unwrap().clone();
            let cpu = cpu_seconds() - cpu_at_start;
            if cpu > limit || since.elapsed().as_secs_f64() > 10.0 * limit {
                eprintln!("cli fuzz: hang ({cpu:.0} CPU-s): {line}");
                std::process::abort();
            }
        }
    });
}

impl Tally {
    /// The statistics line the campaign collects (also printed every 1000 executions, so a
    /// campaign cut short still has its numbers).
    fn line(&self, seconds: f64) -> String {
        format!(
            "fuzz cli: {} execs in {seconds:.1} s, {} ran, {} refused ({} naming another flag), {} distinct messages, {} panics, {} unnamed",
            self.execs,
            self.ran_ok,
            self.refused,
            self.named_other,
            self.distinct.len(),
            self.panics.len(),
            self.unnamed.len()
        )
    }
}

fn run_campaign(execs: u64) -> Tally {
    let dir = std::env::temp_dir().join(format!("camsim-fuzz-cli-{}", std::process::id()));
    fixtures(&dir);
    let lens = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/lenses/dgauss.50mm.dat");
    let mut all = Vec::new();
    leaves(&command(), "", &mut all);
    for l in &all {
        assert!(
            BASES.iter().any(|(w, _)| *w == l.words),
            "`camsim {}` has no base command line in BASES",
            l.words
        );
    }
    let current = Arc::new(Mutex::new((Instant::now(), cpu_seconds(), String::new())));
    watchdog(current.clone(), 60.0);
    let cwd = std::env::current_dir().unwrap();
    // Outputs a mutation leaves at their default (relative) paths land in the fixture folder.
    std::env::set_current_dir(&dir).unwrap();
    let seed = hash_str("cli-args");
    let mut t = Tally::default();
    let start = Instant::now();
    for k in 0..execs {
        if k > 0 && k % 1000 == 0 {
            eprintln!("{}", t.line(start.elapsed().as_secs_f64()));
        }
        let leaf = &all[(k as usize) % all.len()];
        let base = BASES.iter().find(|(w, _)| *w == leaf.words).unwrap().1;
        let mut a = argv(&leaf.words, base, &dir, &lens);
        let mut d = Draw { seed, k, j: 0 };
        let named = mutate(&mut a, leaf, &dir, &mut d);
        let line = a.tokens.join(" ");
        *current.lock().unwrap() = (Instant::now(), cpu_seconds(), line.clone());
        t.execs += 1;
        match execute(&a.tokens, PARSE_ONLY.contains(&leaf.words.as_str())) {
            Err(_) => {
                eprintln!("fuzz cli panic: {line}");
                t.panics.push(line);
            }
            Ok(Ok(_)) => t.ran_ok += 1,
            Ok(Err(msg)) => {
                t.refused += 1;
                // A refusal may name the flag at fault rather than the one mutated (`--curve
                // tabulated` without `--values`): any flag of the subcommand counts, tallied apart.
                let names_other = || leaf.flags.iter().any(|f| msg.contains(f.long.as_str()));
                // clap's own errors point at a token of the command line, quoted.
                let clap_quotes = || {
                    msg.starts_with("error:")
                        && a.tokens.iter().any(|t| msg.contains(&format!("'{t}'")))
                };
                if names_one_of(&msg, &named) || clap_quotes() {
                    // Named what the mutations touched.
                } else if names_other() {
                    t.named_other += 1;
                } else {
                    eprintln!("fuzz cli unnamed: {line}\n  -> {msg}");
                    t.unnamed.push(format!("{line}\n  -> {msg}"));
                }
                if t.distinct.len() < 100_000 {
                    t.distinct.insert(
                        msg.chars()
                            .map(|c| if c.is_ascii_digit() { '#' } else { c })
                            .take(120)
                            .collect(),
                    );
                }
            }
        }
    }
    std::env::set_current_dir(cwd).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    t
}

/// Set in the child process that runs the campaign.
const CHILD_ENV: &str = "CAMSIM_FUZZ_CLI_CHILD";

/// The campaign changes the working directory (a mutation's default output paths land in the
/// fixture folder), which is global to the process, so it runs alone in a child process of this
/// test binary and never moves the directory under the other tests.
fn run_in_child(test_path: &str) {
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args([test_path, "--exact", "--nocapture", "--test-threads=1"])
        .env(CHILD_ENV, "1")
        .status()
        .unwrap();
    assert!(
        status.success(),
        "the fuzz campaign's child process failed: {status}"
    );
}

#[test]
fn mutated_command_lines_never_panic_and_every_refusal_names_its_flag() {
    if std::env::var_os(CHILD_ENV).is_none() {
        return run_in_child(
            "cli::fuzz_args::mutated_command_lines_never_panic_and_every_refusal_names_its_flag",
        );
    }
    let execs = std::env::var("CAMSIM_FUZZ_EXECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let start = Instant::now();
    let t = run_campaign(execs);
    println!("{}", t.line(start.elapsed().as_secs_f64()));
    assert!(
        t.panics.is_empty(),
        "{} panics, first: {}",
        t.panics.len(),
        t.panics[0]
    );
    assert!(
        t.unnamed.is_empty(),
        "{} refusals name none of the mutated flags, e.g.:\n{}",
        t.unnamed.len(),
        t.unnamed
            .iter()
            .take(60)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
    // Power: the mutations reach the commands' own checks, and some command lines still run.
    assert!(t.ran_ok > 0 && t.distinct.len() > 50, "{t:?}");
}
