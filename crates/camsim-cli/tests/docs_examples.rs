//! The worked examples in `README.md` and `docs/` print what the binary prints (issue 26:
//! `docs/oracle.md` showed a `--pit-seed 0` verdict after the default changed). Each fenced block
//! right after a
//! `<!-- Checked by …docs_examples.rs … -->` marker (quick, self-contained examples only: not the
//! illustrative ones with placeholder files or hour-long runs) is run in a scratch folder, in
//! order; the lines after a `$ camsim` command are its expected output, where `  ...` skips actual
//! lines and a trailing `# ...` comment line is ignored.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The checkout root (this crate is `crates/camsim-cli`).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// One documented command and the output the docs show for it.
#[derive(Debug)]
struct Example {
    args: Vec<String>,
    expected: Vec<String>,
}

/// The examples of every fenced block in `text` that holds `$ camsim` lines.
fn examples(text: &str) -> Vec<Vec<Example>> {
    let mut blocks = Vec::new();
    let (mut in_block, mut checked, mut marked) = (false, false, false);
    let mut block: Vec<Example> = Vec::new();
    for line in text.lines() {
        if line.starts_with("```") {
            if in_block && checked && !block.is_empty() {
                blocks.push(std::mem::take(&mut block));
            }
            in_block = !in_block;
            checked = in_block && marked;
            block.clear();
        } else if !in_block {
            if !line.trim().is_empty() {
                marked = line.contains("<!-- Checked by") && line.contains("docs_examples.rs");
            }
        } else {
            if let Some(command) = line.strip_prefix("$ camsim ") {
                let args = command.split_whitespace().map(str::to_owned).collect();
                block.push(Example {
                    args,
                    expected: Vec::new(),
                });
            } else if let Some(last) = block.last_mut()
                && !line.trim_start().starts_with('#')
            {
                last.expected.push(line.to_owned());
            }
        }
    }
    blocks
}

/// Where `actual` departs from `expected` (`  ...` skips to the next expected line), if anywhere.
fn mismatch(expected: &[String], actual: &[&str]) -> Option<String> {
    let mut a = 0;
    let mut skipping = false;
    for e in expected {
        if e.trim() == "..." {
            skipping = true;
            continue;
        }
        // A trailing comment after wide spacing is for the reader.
        let e = e.split("   #").next().unwrap().trim_end();
        while skipping && a < actual.len() && actual[a] != e {
            a += 1;
        }
        skipping = false;
        match actual.get(a) {
            Some(got) if *got == e => a += 1,
            got => return Some(format!("expected {e:?}\n     got {got:?}")),
        }
    }
    None
}

fn run(dir: &Path, args: &[String]) -> String {
    let data = root().join("data/");
    let args: Vec<String> = args
        .iter()
        .map(|a| match a.strip_prefix("data/") {
            Some(rest) => format!("{}{rest}", data.display()),
            None => a.clone(),
        })
        .collect();
    let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args(&args)
        .current_dir(dir)
        .output()
        .unwrap();
    // Paths the command prints read as the docs spell them.
    String::from_utf8_lossy(&out.stdout).replace(&data.display().to_string(), "data/")
}

/// Every marked block of `doc` (relative to the checkout), run in order in one scratch folder:
/// each mismatch, and the scratch folder.
fn check_doc(doc: &str) -> (Vec<String>, PathBuf) {
    let text = std::fs::read_to_string(root().join(doc)).unwrap();
    let blocks = examples(&text);
    assert!(
        !blocks.is_empty(),
        "{doc}: no checked `$ camsim` examples found"
    );
    let tag = doc.replace(['/', '.'], "-");
    let dir = std::env::temp_dir().join(format!("camsim-docs-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut problems = Vec::new();
    for block in &blocks {
        for ex in block {
            let out = run(&dir, &ex.args);
            let lines: Vec<&str> = out.lines().collect();
            if let Some(m) = mismatch(&ex.expected, &lines) {
                problems.push(format!(
                    "{doc}: $ camsim {}\n  {m}\n--- actual:\n{out}",
                    ex.args.join(" ")
                ));
            }
        }
    }
    (problems, dir)
}

#[test]
fn readme_and_docs_quick_examples_print_what_they_show() {
    let mut problems = Vec::new();
    for doc in ["README.md", "docs/scene-format.md", "docs/datasets.md"] {
        let (p, dir) = check_doc(doc);
        problems.extend(p);
        std::fs::remove_dir_all(&dir).unwrap();
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn oracle_md_examples_print_what_the_docs_show() {
    let (mut problems, dir) = check_doc("docs/oracle.md");
    // The example's 16-spp render judged as 256 spp: a variance-scale mismatch, named as such
    // before any lens fit (and the right --spp above gives the fit, not this).
    let wrong: Vec<String> = "check-image data/scenes/oracle_occlusion.json render.exr --spp 256"
        .split(' ')
        .map(String::from)
        .collect();
    let out = run(&dir, &wrong);
    if !out.contains("check --spp: the image is") || out.contains("fitted CoC") {
        problems.push(format!("--spp 256 not named as a variance mismatch: {out}"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Power twin: the comparison catches a changed number and honours `...`; only marked blocks run.
#[test]
fn the_comparison_catches_a_stale_line_and_skips_elisions() {
    let doc = "```\n$ camsim unmarked\n```\n<!-- Checked by docs_examples.rs -->\n```\n$ camsim coc\nout\n```\n";
    let blocks = examples(doc);
    assert_eq!(blocks.len(), 1);
    assert_eq!(
        (blocks[0][0].args.clone(), blocks[0][0].expected.clone()),
        (vec!["coc".to_owned()], vec!["out".to_owned()])
    );
    let expected: Vec<String> = ["a", "  ...", "z   # note"].map(String::from).into();
    assert_eq!(mismatch(&expected, &["a", "b", "c", "z"]), None);
    assert!(mismatch(&expected, &["a", "b", "y"]).is_some());
    let stale = vec!["p = 0.5".to_owned()];
    assert!(mismatch(&stale, &["p = 0.6"]).is_some());
}
