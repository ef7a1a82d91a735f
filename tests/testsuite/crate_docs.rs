//! The module lists in the crate's doc comments (`src/lib.rs` and every file that declares public
//! modules and has a `//! * [`name`] — …` list) name exactly the public modules the file declares.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Plain module links (`[`name`]`, no path) on the bullet lines of the file's `//!` list,
/// continuation lines included.
fn listed(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut in_bullet = false;
    for line in text.lines().take_while(|l| l.starts_with("//!")) {
        let body = line.trim_start_matches("//!");
        if body.starts_with(" * [`") {
            in_bullet = true;
        } else if !body.starts_with("   ") {
            in_bullet = false;
        }
        if !in_bullet {
            continue;
        }
        for part in body.split("[`").skip(1) {
            let name = part.split('`').next().unwrap_or("");
            if part[name.len()..].starts_with("`]")
                && !name.is_empty()
                && name
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            {
                out.insert(name.to_string());
            }
        }
    }
    out
}

fn declared(text: &str) -> BTreeSet<String> {
    text.lines()
        .filter_map(|l| l.strip_prefix("pub mod "))
        .map(|l| {
            l.trim_end_matches(';')
                .trim_end_matches('{')
                .trim()
                .to_string()
        })
        .collect()
}

#[test]
fn module_lists_match_the_modules() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut checked = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let (list, mods) = (listed(&text), declared(&text));
        // A bullet list in a file without public modules lists something else (functions).
        if list.is_empty() || mods.is_empty() {
            continue;
        }
        let missing: Vec<_> = mods.difference(&list).collect();
        let stale: Vec<_> = list.difference(&mods).collect();
        assert!(
            missing.is_empty() && stale.is_empty(),
            "{}: the module list lacks {missing:?} and names {stale:?}, which the file does not declare",
            f.display()
        );
        checked.push(f.strip_prefix(&src).unwrap().display().to_string());
    }
    assert!(
        checked.iter().any(|f| f == "lib.rs"),
        "src/lib.rs has no module list (checked: {checked:?})"
    );
}
