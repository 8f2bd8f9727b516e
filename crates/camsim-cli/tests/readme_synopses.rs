//! The README's command synopses agree with the binary's `--help` (clap is the source of truth):
//! every flag a synopsis shows exists, a flag shown bare is one clap requires (it is on the usage
//! line), and a flag shown in `[...]` is one clap does not require.

use std::process::Command;

/// Commands whose second word is a subcommand.
const NESTED: [&str; 6] = [
    "sample",
    "check-samples",
    "post",
    "dataset",
    "export",
    "hash",
];

/// A flag of a synopsis and how the README shows it.
#[derive(Debug)]
struct Shown {
    flag: String,
    required: bool,
}

/// The subcommand path and flags of one synopsis line (`None` for lines that name alternatives).
fn parse(line: &str) -> Option<(Vec<String>, Vec<Shown>)> {
    // Stop at a comment or a shell redirection.
    let line = line.split(" #").next()?.split(" > ").next()?;
    let mut words = line.split_whitespace().skip(1);
    let mut path = vec![words.next()?.to_string()];
    if NESTED.contains(&path[0].as_str()) {
        path.push(words.next()?.to_string());
    }
    // Alternatives (`eval|table`), a flag, or not a command at all (`camsim = { version … }`).
    let is_command = |w: &String| w.chars().all(|c| c.is_ascii_lowercase() || c == '-');
    if path.iter().any(|w| w.starts_with('-') || !is_command(w)) {
        return None;
    }
    let (mut brackets, mut parens) = (0i32, 0i32);
    let mut flags = Vec::new();
    let words: Vec<&str> = words.collect();
    for (i, &word) in words.iter().enumerate() {
        let previous = if i > 0 { words[i - 1] } else { "" };
        let next = words.get(i + 1);
        brackets += word.matches('[').count() as i32;
        parens += word.matches('(').count() as i32;
        let bare = word.trim_start_matches(['[', '(']);
        if let Some(name) = bare.strip_prefix("--") {
            let name: String = name
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect();
            // A flag in parentheses or beside a bare `|` is one of alternatives clap requires as
            // a group: not judged alone.
            let alternative = previous == "|" || next == Some(&"|");
            if parens == 0 && !alternative {
                flags.push(Shown {
                    flag: format!("--{name}"),
                    required: brackets == 0,
                });
            }
        }
        brackets -= word.matches(']').count() as i32;
        parens -= word.matches(')').count() as i32;
    }
    Some((path, flags))
}

/// Every synopsis: a code line starting with `camsim ` that shows optional flags (`[...]`), so
/// that it claims which flags are required. Example commands with concrete values (`--spp 256`)
/// and a mode's own line (`scene --check FILE`) are not synopses.
fn synopses(readme: &str) -> Vec<&str> {
    readme
        .lines()
        .filter(|l| l.starts_with("    camsim ") || l.starts_with("camsim "))
        .filter(|l| l.split(" #").next().is_some_and(|l| l.contains('[')))
        .map(str::trim)
        .collect()
}

#[test]
fn readme_synopses_match_the_binarys_help() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap();
    let mut problems = Vec::new();
    let mut checked = 0;
    for line in synopses(&readme) {
        let Some((path, flags)) = parse(line) else {
            continue;
        };
        let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
            .args(&path)
            .arg("--help")
            .output()
            .unwrap();
        let help = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(
            out.status.success(),
            "camsim {} --help failed",
            path.join(" ")
        );
        let usage = help
            .lines()
            .find(|l| l.starts_with("Usage:"))
            .unwrap_or_default();
        // A required group `<--spp <SPP>|--sequential>` puts each of its flags on the usage line.
        let on_usage = |flag: &str| {
            usage
                .split(|c: char| c.is_whitespace() || c == '|')
                .any(|w| w.trim_start_matches(['<', '[']).trim_end_matches('>') == flag)
        };
        for s in flags {
            let listed = help
                .split(|c: char| c.is_whitespace() || c == ',' || c == '=')
                .any(|w| w == s.flag);
            if !listed {
                problems.push(format!("{line}\n  {}: not in --help", s.flag));
            } else if s.required != on_usage(&s.flag) {
                problems.push(format!(
                    "{line}\n  {}: README shows it {}, clap {}",
                    s.flag,
                    if s.required { "required" } else { "optional" },
                    if on_usage(&s.flag) {
                        "requires it"
                    } else {
                        "does not require it"
                    }
                ));
            }
            checked += 1;
        }
    }
    assert!(checked > 30, "only {checked} flags checked");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Power twin: the parser sees what a synopsis says.
#[test]
fn the_synopsis_parser_reads_required_optional_and_grouped_flags() {
    let (path, flags) =
        parse("camsim poisson (--n N | --radius R) --domain square [--seed 0] > x.csv").unwrap();
    assert_eq!(path, ["poisson"]);
    let got: Vec<(&str, bool)> = flags
        .iter()
        .map(|s| (s.flag.as_str(), s.required))
        .collect();
    assert_eq!(got, [("--domain", true), ("--seed", false)]);
    let (path, _) = parse("camsim sample aperture --shape circle").unwrap();
    assert_eq!(path, ["sample", "aperture"]);
    assert!(parse("camsim hash eval|table|stream ...").is_none());
    let (_, flags) = parse("camsim poisson --seed-set | --kernel [--json]").unwrap();
    assert_eq!(
        flags.len(),
        1,
        "alternatives are not judged alone: {flags:?}"
    );
    assert!(parse("camsim = { version = \"0.1\" }").is_none());
}
