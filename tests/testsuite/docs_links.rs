//! The repository's documentation stands on its own:
//! * every Markdown file a file cites by name (`docs/model.md`, `model.md` for a file of `docs/`,
//!   `data/trajectories/README.md`, …) exists, and every `§N` cited with it
//!   (`docs/model.md §10.4`, `` `docs/loihi.md` §2 ``, `docs/nest.md §4–6`, `§10 item 15`, …) is a
//!   numbered heading of that file; inside `docs/`, a bare `§N` must be a heading of the file itself;
//! * every relative Markdown link (`[text](path)`) resolves to a file or directory;
//! * no file points at the material outside the repository it was written from.
//!
//! Files are those git lists as tracked, plus untracked files that are not ignored (so a new file is
//! checked before it is committed).

use crate::common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Markdown files written outside the repository and named in code and docs: a sweep stage's
/// `section.md` in its cache artifact, `tools/bench.sh`'s `bench.md` in its work directory.
const GENERATED_IN_THE_CACHE: [&str; 2] = ["section.md", "bench.md"];

/// Path fragments that point outside the repository (built by concatenation so that this file does
/// not contain them itself).
fn outside_pointers() -> Vec<String> {
    [
        ["..", "/shared"].concat(),
        ["shared", "/reference"].concat(),
        ["/work", "/shared"].concat(),
        ["../", "reference/"].concat(),
    ]
    .to_vec()
}

/// (path relative to the root, text) of every tracked or unignored untracked UTF-8 text file.
fn repository_texts(root: &Path) -> Vec<(String, String)> {
    let out = std::process::Command::new("git")
        .args([
            "ls-files",
            "--cached",
            "--others",
            "--exclude-standard",
            "-z",
        ])
        .current_dir(root)
        .output()
        .expect("tests/testsuite/docs_links.rs needs `git` to list the repository's files");
    assert!(
        out.status.success(),
        "`git ls-files` failed in {}: {}",
        root.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let names: BTreeSet<String> = String::from_utf8(out.stdout)
        .expect("file names are UTF-8")
        .split('\0')
        .filter(|n| !n.is_empty())
        .map(str::to_string)
        .collect();
    names
        .into_iter()
        .filter_map(|name| {
            let bytes = std::fs::read(root.join(&name)).ok()?; // listed but deleted: nothing to check
            let text = String::from_utf8(bytes).ok()?; // binary
            (!text.contains('\0')).then_some((name, text))
        })
        .collect()
}

/// The section numbers of a Markdown file's headings: `## 10. Paper vs code` → "10",
/// `### 1.3 Drawing the targets` → "1.3", `### 2b. The legacy call` → "2b". Fenced code is skipped.
fn headings(text: &str) -> BTreeSet<String> {
    let mut in_fence = false;
    let mut out = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
            continue;
        }
        if in_fence || !line.starts_with('#') {
            continue;
        }
        let title = line.trim_start_matches('#').trim_start();
        let title = title.strip_prefix('§').unwrap_or(title);
        let (number, rest) = section_token(title);
        if !number.is_empty() && (rest.is_empty() || rest.starts_with([' ', '.'])) {
            out.insert(number);
        }
    }
    out
}

/// A section number at the start of `s`: digits, then `.digits` groups, then an optional lowercase
/// letter directly after the digits ("2b"). Returns the number and the rest.
fn section_token(s: &str) -> (String, &str) {
    let b = s.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i > start
    };
    if !digits(&mut i) {
        return (String::new(), s);
    }
    while i + 1 < b.len() && b[i] == b'.' && b[i + 1].is_ascii_digit() {
        i += 1;
        digits(&mut i);
    }
    if i < b.len()
        && b[i].is_ascii_lowercase()
        && (i + 1 == b.len() || !b[i + 1].is_ascii_alphanumeric())
    {
        i += 1;
    }
    (s[..i].to_string(), &s[i..])
}

/// "10.2" and "3" → 10.2, 10.3; "0" and "10" → 0..=10; "6.2" and "6.4" → 6.2, 6.3, 6.4.
fn expand_range(start: &str, end: &str) -> Vec<String> {
    let (prefix, first) = match start.rsplit_once('.') {
        Some((p, l)) => (format!("{p}."), l),
        None => (String::new(), start),
    };
    let last = end.rsplit_once('.').map_or(end, |(_, l)| l);
    match (first.parse::<u32>(), last.parse::<u32>()) {
        (Ok(a), Ok(b)) if a <= b => (a..=b).map(|k| format!("{prefix}{k}")).collect(),
        _ => vec![start.to_string(), end.to_string()],
    }
}

/// Parses a `§` list at the start of `s` (which starts with '§'): "§7, §10.12", "§10.2–3",
/// "§0 and §8", "§4–6", "§10 item 15", "§10 items 10–11". Returns the cited numbers and the number of
/// bytes consumed.
fn section_list(s: &str) -> (Vec<String>, usize) {
    let mut cited = Vec::new();
    let mut pos = 0;
    while let Some(after) = s[pos..].strip_prefix('§') {
        let (first, rest) = section_token(after.trim_start());
        if first.is_empty() {
            break;
        }
        pos = s.len() - rest.len();
        let mut numbers = vec![first.clone()];
        // A range: "–3", "–§10", "-6.4".
        let r = s[pos..].trim_start_matches(' ');
        if let Some(r2) = r.strip_prefix('–').or_else(|| r.strip_prefix('-')) {
            let r2 = r2.strip_prefix('§').unwrap_or(r2);
            let (end, rest) = section_token(r2);
            if !end.is_empty() {
                numbers = expand_range(&first, &end);
                pos = s.len() - rest.len();
            }
        }
        // Items of a section: "§10 item 15", "§10 items 10–11".
        let r = &s[pos..];
        if let Some(r2) = r
            .strip_prefix(" items ")
            .or_else(|| r.strip_prefix(" item "))
        {
            let (a, rest) = section_token(r2);
            if !a.is_empty() {
                let (b, rest) = match rest.strip_prefix('–').map(section_token) {
                    Some((b, rest)) if !b.is_empty() => (b, rest),
                    _ => (a.clone(), rest),
                };
                numbers = expand_range(&format!("{first}.{a}"), &b);
                pos = s.len() - rest.len();
            }
        }
        cited.extend(numbers);
        // Another entry: ", §…" or " and §…".
        let r = &s[pos..];
        let next = [", ", " and ", ","]
            .iter()
            .find_map(|sep| r.strip_prefix(sep).filter(|t| t.starts_with('§')));
        match next {
            Some(t) => pos = s.len() - t.len(),
            None => break,
        }
    }
    (cited, pos)
}

struct Checker {
    root: PathBuf,
    problems: Vec<String>,
}

impl Checker {
    /// Where a cited `.md` path points: a bare name in `docs/` first, then beside the citing file,
    /// then from the repository root.
    fn resolve(&self, file_dir: &Path, path: &str) -> Option<PathBuf> {
        let mut candidates = vec![self.root.join(file_dir).join(path), self.root.join(path)];
        if !path.contains('/') {
            candidates.insert(0, self.root.join("docs").join(path));
        }
        candidates
            .into_iter()
            .find(|p| p.is_file() && self.inside(p))
    }

    /// Whether an existing path lies inside the repository (a `../` path may leave it).
    fn inside(&self, p: &Path) -> bool {
        let root = self.root.canonicalize().expect("repository root");
        p.canonicalize().is_ok_and(|c| c.starts_with(root))
    }

    fn doc_headings(&self, doc: &Path) -> Option<BTreeSet<String>> {
        std::fs::read_to_string(doc).ok().map(|t| headings(&t))
    }

    fn check_sections(&mut self, at: &str, doc: &Path, shown: &str, cited: &[String]) {
        let Some(have) = self.doc_headings(doc) else {
            return;
        };
        for n in cited {
            if !have.contains(n) {
                self.problems.push(format!(
                    "{at}: cites {shown} §{n}, which has no heading §{n}"
                ));
            }
        }
    }

    /// Citations of `docs/` files (with or without the `docs/` prefix) in one file, with their
    /// § lists.
    fn check_citations(&mut self, name: &str, text: &str) {
        let file_dir = Path::new(name).parent().unwrap_or(Path::new(""));
        let in_docs = name.starts_with("docs/") && name.ends_with(".md");
        let mut consumed = vec![false; text.len()];
        let bytes = text.as_bytes();
        let mut i = 0;
        while let Some(off) = text[i..].find(".md") {
            let end = i + off + 3;
            let mut start = i + off;
            while start > 0
                && (bytes[start - 1].is_ascii_alphanumeric() || b"_-/.".contains(&bytes[start - 1]))
            {
                start -= 1;
            }
            i = end;
            let path = &text[start..end];
            let stem = &path[..path.len() - 3];
            if stem.is_empty()
                || stem.ends_with('/')
                || end < text.len() && bytes[end].is_ascii_alphanumeric()
            {
                continue;
            }
            let line = text[..start].matches('\n').count() + 1;
            let at = format!("{name}:{line}");
            if path.starts_with("//") {
                continue; // part of a URL
            }
            if GENERATED_IN_THE_CACHE.contains(&path) {
                continue; // a file a stage writes into its artifact, not a document
            }
            // A § list right after the name, possibly after a closing backtick, parenthesis or
            // bracket, or inside parentheses: `name §1`, `` `name` §1 ``, `(name) §1`, `name (§0–§10)`.
            let mut j = end;
            while j < text.len() && b"`)]*".contains(&bytes[j]) {
                j += 1;
            }
            let k = j + text[j..].len() - text[j..].trim_start_matches(' ').len();
            let k = if text[k..].starts_with("(§") {
                k + 1
            } else {
                k
            };
            let cited = if k > j && text[k..].starts_with('§') {
                let (cited, used) = section_list(&text[k..]);
                consumed[k..k + used].iter_mut().for_each(|c| *c = true);
                cited
            } else {
                Vec::new()
            };
            match self.resolve(file_dir, path) {
                Some(target) => self.check_sections(&at, &target, path, &cited),
                None => self
                    .problems
                    .push(format!("{at}: cites {path}, which does not exist")),
            }
        }
        if in_docs {
            // A bare § in a docs file refers to the file itself.
            let own = self.root.join(name);
            for (p, _) in text.match_indices('§') {
                if consumed[p] {
                    continue;
                }
                let line = text[..p].matches('\n').count() + 1;
                let (cited, _) = section_list(&text[p..]);
                let shown = format!("{name} (itself)");
                self.check_sections(&format!("{name}:{line}"), &own, &shown, &cited);
            }
        }
    }

    /// Relative links of a Markdown file: `[text](target)` and `![](target)`.
    fn check_links(&mut self, name: &str, text: &str) {
        let dir = self
            .root
            .join(Path::new(name).parent().unwrap_or(Path::new("")));
        let mut in_fence = false;
        for (n, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("```") {
                in_fence = !in_fence;
            }
            if in_fence {
                continue;
            }
            for (p, _) in line.match_indices("](") {
                let rest = &line[p + 2..];
                let Some(close) = rest.find(')') else {
                    continue;
                };
                let target = rest[..close].split_whitespace().next().unwrap_or("");
                let path = target.split('#').next().unwrap_or("");
                let external = ["http://", "https://", "mailto:"]
                    .iter()
                    .any(|s| target.starts_with(s));
                if path.is_empty() || external {
                    continue;
                }
                if !(dir.join(path).exists() && self.inside(&dir.join(path))) {
                    self.problems.push(format!(
                        "{name}:{}: link to {target}, which does not exist",
                        n + 1
                    ));
                }
            }
        }
    }
}

#[test]
fn cited_docs_and_sections_exist_and_nothing_points_outside_the_repository() {
    let root = common::repo_root();
    let files = repository_texts(&root);
    assert!(
        files.iter().any(|(n, _)| n == "docs/model.md"),
        "the file list does not contain docs/model.md; is {} the repository?",
        root.display()
    );
    let mut checker = Checker {
        root,
        problems: Vec::new(),
    };
    let pointers = outside_pointers();
    for (name, text) in &files {
        for (n, line) in text.lines().enumerate() {
            for p in pointers.iter().filter(|p| line.contains(p.as_str())) {
                checker.problems.push(format!(
                    "{name}:{}: refers to `{p}`, outside the repository",
                    n + 1
                ));
            }
        }
        checker.check_citations(name, text);
        if name.ends_with(".md") {
            checker.check_links(name, text);
        }
    }
    assert!(
        checker.problems.is_empty(),
        "{} documentation problem(s):\n{}",
        checker.problems.len(),
        checker.problems.join("\n")
    );
}

#[test]
fn section_lists_parse_as_cited() {
    let parse = |s: &str| section_list(s).0;
    assert_eq!(parse("§10.2–3)"), ["10.2", "10.3"]);
    assert_eq!(parse("§7, §10.12)"), ["7", "10.12"]);
    assert_eq!(parse("§0 and §8, docs"), ["0", "8"]);
    assert_eq!(parse("§4–6: iaf"), ["4", "5", "6"]);
    assert_eq!(
        parse("§0–§10)"),
        (0..=10).map(|k| k.to_string()).collect::<Vec<_>>()
    );
    assert_eq!(parse("§6.2–6.4):"), ["6.2", "6.3", "6.4"]);
    assert_eq!(parse("§10 item 15)"), ["10.15"]);
    assert_eq!(parse("§10 items 10–11)."), ["10.10", "10.11"]);
    assert_eq!(parse("§2b)"), ["2b"]);
    assert_eq!(parse("§5. The"), ["5"]);
    assert_eq!(parse("§10 and findings"), ["10"]);
    let h = headings("# Title\n## 0. Table\n### 1.3 Drawing\n### 2b. Legacy\n```\n# 9 not a heading\n```\n## NEST input\n");
    assert_eq!(h.into_iter().collect::<Vec<_>>(), ["0", "1.3", "2b"]);
}
