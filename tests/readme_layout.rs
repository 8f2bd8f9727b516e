//! The README's layout table matches the tree: every path it names exists, and every top-level
//! folder and every entry of `src/` is named in it.

use std::collections::BTreeSet;
use std::path::Path;

/// The backquoted paths in the first column of the README's `## Layout` table.
fn layout_paths(readme: &str) -> Vec<String> {
    let table = readme
        .split("\n## Layout\n")
        .nth(1)
        .expect("README has a ## Layout section")
        .split("\n## ")
        .next()
        .unwrap();
    table
        .lines()
        .filter_map(|l| l.strip_prefix("| "))
        .filter_map(|l| l.split(" |").next())
        .flat_map(|cell| cell.split('`').skip(1).step_by(2).map(str::to_owned))
        .collect()
}

/// The files git tracks (so scratch and build output do not count), or `None` without git.
fn tracked_files(root: &Path) -> Option<Vec<String>> {
    let out = std::process::Command::new("git")
        .args(["-C", root.to_str()?, "ls-files"])
        .output()
        .ok()?;
    out.status.success().then(|| {
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(str::to_owned)
            .collect()
    })
}

#[test]
fn readme_layout_table_matches_the_tree() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let listed = layout_paths(&readme);
    assert!(listed.len() > 10, "{listed:?}");
    for p in &listed {
        assert!(
            root.join(p).exists(),
            "README layout names `{p}`, not in the tree"
        );
    }
    let listed: BTreeSet<String> = listed
        .iter()
        .map(|p| p.trim_end_matches('/').to_owned())
        .collect();
    // Every tracked entry of src/ (lib.rs aside) and every tracked top-level folder has a row.
    let Some(files) = tracked_files(root) else {
        eprintln!("no git here: only the listed paths were checked");
        return;
    };
    let mut wanted = BTreeSet::new();
    for f in &files {
        let mut parts = f.split('/');
        let (first, second) = (parts.next().unwrap(), parts.next());
        match (first, second) {
            ("src", Some(entry)) if entry != "lib.rs" => wanted.insert(format!("src/{entry}")),
            (dir, Some(_)) if !dir.starts_with('.') => wanted.insert(dir.to_owned()),
            _ => false,
        };
    }
    wanted.remove("src");
    for want in &wanted {
        assert!(
            listed.contains(want),
            "`{want}` is in the tree but not in the README layout table"
        );
    }
}

#[test]
fn layout_parser_finds_the_first_column_only() {
    let text = "# x\n\n## Layout\n\n| path | what |\n|---|---|\n| `src/a/`, `src/b.rs` | has `not/a/path` |\n\n## Next\n| `z` | |\n";
    assert_eq!(layout_paths(text), ["src/a/", "src/b.rs"]);
}
