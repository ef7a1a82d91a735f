//! The crate's layers (docs/architecture.md), checked from the code: every `crate::`, `super::`
//! and `self::` path in `src/` (in `use` items and in code) is resolved to the file of the module
//! it names, and
//!
//! * a module may import only modules of a lower layer ([`LAYERS`]), and the science and the
//!   engine never import each other;
//! * the file-level import graph has no cycle (a module declaring or re-exporting its own
//!   submodules is containment, not an import, so parent → child edges are left out);
//! * every `impl Stage` is in `src/stages/`, and only `src/stages/mod.rs` names stage kinds;
//! * the science reads and writes Parquet only where [`PARQUET_IN_SCIENCE`] says why.
//!
//! A failure names the file, the line and the import, and says which rule it breaks.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};

use syn::visit::Visit;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Group {
    /// Plain helpers and data formats every layer may use.
    Base,
    /// Pure functions on plain data: no stage, no cache, no artifact path.
    Science,
    /// The pipeline engine: knows the `Stage` trait, no stage kind and no science.
    Engine,
    /// One file per stage kind, and the graph of instances.
    Stages,
    /// The command line.
    Cli,
}

/// Every top-level module with its group and rank: a module may import a module of lower rank,
/// except that the science and the engine never import each other. Within a group, ranks order
/// the modules (e.g. `sim` builds on `network`, `figures` draws what `analysis` computes).
const LAYERS: &[(&str, Group, u8)] = &[
    ("simd", Group::Base, 0),
    ("rng", Group::Base, 0),
    ("table", Group::Base, 0),
    ("text", Group::Base, 0),
    ("config", Group::Base, 1),
    ("numbers", Group::Base, 2),
    ("review", Group::Base, 2),
    ("stats", Group::Science, 10),
    ("network", Group::Science, 11),
    ("sim", Group::Science, 12),
    ("analysis", Group::Science, 13),
    ("figures", Group::Science, 14),
    ("report", Group::Science, 15),
    ("pipeline", Group::Engine, 20),
    ("stages", Group::Stages, 30),
    ("cli", Group::Cli, 40),
];

/// The science files that read or write Parquet, and why: everything else in the science works on
/// tables in memory, and only stages (through the engine's `Ctx`) touch artifacts.
const PARQUET_IN_SCIENCE: &[(&str, &str)] = &[
    (
        "analysis/nest_comparison/engine.rs",
        "the files exchanged with NEST itself (`nest.engine = \"nest-simulator\"`), in a directory the stage hands it",
    ),
    (
        "analysis/trajectories/load.rs",
        "target trajectories the user brings as Parquet (`[readout] trajectories`)",
    ),
];

#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Violation {
    file: String,
    line: usize,
    what: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "src/{}:{}: {}", self.file, self.line, self.what)
    }
}

/// One module: its path from the crate root and the file it lives in (inline modules share their
/// parent's file).
struct Module {
    file: String,
}

struct Tree {
    /// Module path → module.
    modules: BTreeMap<Vec<String>, Module>,
    /// File → its parsed syntax and the module path of the file's top.
    files: BTreeMap<String, (syn::File, Vec<String>)>,
}

fn rel(src: &Path, p: &Path) -> String {
    p.strip_prefix(src)
        .unwrap_or(p)
        .to_string_lossy()
        .replace('\\', "/")
}

fn path_attr(attrs: &[syn::Attribute]) -> Option<String> {
    attrs.iter().find_map(|a| {
        if !a.path().is_ident("path") {
            return None;
        }
        match &a.meta {
            syn::Meta::NameValue(nv) => match &nv.value {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s),
                    ..
                }) => Some(s.value()),
                _ => None,
            },
            _ => None,
        }
    })
}

/// Reads the module tree from `src/lib.rs`, following `mod` items (and `#[path]`) as rustc does.
fn load_tree(src: &Path) -> Result<Tree, String> {
    let mut tree = Tree {
        modules: BTreeMap::new(),
        files: BTreeMap::new(),
    };
    load_file(src, &src.join("lib.rs"), Vec::new(), &mut tree)?;
    Ok(tree)
}

fn load_file(src: &Path, file: &Path, module: Vec<String>, tree: &mut Tree) -> Result<(), String> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    let syntax =
        syn::parse_file(&text).map_err(|e| format!("cannot parse {}: {e}", file.display()))?;
    let name = rel(src, file);
    tree.modules
        .insert(module.clone(), Module { file: name.clone() });
    // Where `mod x;` looks for x: beside a `mod.rs`/`lib.rs`, else in the folder named after the file.
    let stem = file.file_stem().unwrap().to_string_lossy().to_string();
    let dir = file.parent().unwrap().to_path_buf();
    let child_dir = if stem == "mod" || stem == "lib" {
        dir.clone()
    } else {
        dir.join(&stem)
    };
    load_items(src, &syntax.items, &module, &dir, &child_dir, &name, tree)?;
    tree.files.insert(name, (syntax, module));
    Ok(())
}

fn load_items(
    src: &Path,
    items: &[syn::Item],
    module: &[String],
    file_dir: &Path,
    child_dir: &Path,
    file: &str,
    tree: &mut Tree,
) -> Result<(), String> {
    for item in items {
        let syn::Item::Mod(m) = item else { continue };
        let mut path = module.to_vec();
        path.push(m.ident.to_string());
        match &m.content {
            Some((_, inner)) => {
                tree.modules.insert(
                    path.clone(),
                    Module {
                        file: file.to_string(),
                    },
                );
                let dir = child_dir.join(m.ident.to_string());
                load_items(src, inner, &path, file_dir, &dir, file, tree)?;
            }
            None => {
                let target = match path_attr(&m.attrs) {
                    Some(p) => file_dir.join(p),
                    None => {
                        let a = child_dir.join(format!("{}.rs", m.ident));
                        let b = child_dir.join(m.ident.to_string()).join("mod.rs");
                        if a.exists() {
                            a
                        } else {
                            b
                        }
                    }
                };
                load_file(src, &target, path, tree)?;
            }
        }
    }
    Ok(())
}

/// One reference from a file to a module path.
struct Reference {
    /// The module the reference is written in.
    module: Vec<String>,
    segments: Vec<String>,
    line: usize,
    text: String,
    /// For a `use` item, the name it brings into scope.
    binds: Option<String>,
}

/// Collects every path of one file, with the module each is written in.
struct Collector {
    module: Vec<String>,
    refs: Vec<Reference>,
    /// `impl Stage for …` and `StageKind::new/family(…)` lines.
    stage_impls: Vec<usize>,
    kind_definitions: Vec<usize>,
    parquet_io: Vec<(usize, String)>,
}

fn segments(p: &syn::Path) -> Vec<String> {
    p.segments.iter().map(|s| s.ident.to_string()).collect()
}

impl Collector {
    fn push(&mut self, segs: Vec<String>, line: usize) {
        self.push_binding(segs, line, None);
    }

    fn push_binding(&mut self, segs: Vec<String>, line: usize, binds: Option<String>) {
        if segs.is_empty() {
            return;
        }
        if matches!(
            segs.last().map(String::as_str),
            Some("read_parquet" | "write_parquet")
        ) {
            self.parquet_io.push((line, segs.join("::")));
        }
        self.refs.push(Reference {
            module: self.module.clone(),
            text: segs.join("::"),
            segments: segs,
            line,
            binds,
        });
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree, line: usize) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree, line);
                prefix.pop();
            }
            syn::UseTree::Name(n) => {
                let mut s = prefix.clone();
                if n.ident != "self" {
                    s.push(n.ident.to_string());
                }
                let binds = s.last().cloned();
                self.push_binding(s, line, binds);
            }
            syn::UseTree::Rename(r) => {
                let mut s = prefix.clone();
                if r.ident != "self" {
                    s.push(r.ident.to_string());
                }
                self.push_binding(s, line, Some(r.rename.to_string()));
            }
            syn::UseTree::Glob(_) => self.push(prefix.clone(), line),
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(prefix, t, line);
                }
            }
        }
    }
}

impl<'ast> Visit<'ast> for Collector {
    fn visit_item_mod(&mut self, m: &'ast syn::ItemMod) {
        // Out-of-line modules are files of their own.
        if m.content.is_some() {
            self.module.push(m.ident.to_string());
            syn::visit::visit_item_mod(self, m);
            self.module.pop();
        }
    }

    fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
        let line = u.use_token.span.start().line;
        self.use_tree(&mut Vec::new(), &u.tree, line);
    }

    fn visit_path(&mut self, p: &'ast syn::Path) {
        if let Some(first) = p.segments.first() {
            let line = first.ident.span().start().line;
            let segs = segments(p);
            if segs.len() == 2
                && segs[0] == "StageKind"
                && (segs[1] == "new" || segs[1] == "family")
            {
                self.kind_definitions.push(line);
            }
            self.push(segs, line);
        }
        syn::visit::visit_path(self, p);
    }

    fn visit_item_impl(&mut self, i: &'ast syn::ItemImpl) {
        if let Some((_, path, _)) = &i.trait_ {
            if path.segments.last().is_some_and(|s| s.ident == "Stage") {
                self.stage_impls.push(i.impl_token.span.start().line);
            }
        }
        syn::visit::visit_item_impl(self, i);
    }
}

impl Tree {
    /// The module `segs` names, written in `module` (`None`: another crate or a local item), and
    /// whether the whole path is that module (rather than an item in it).
    fn resolve(
        &self,
        module: &[String],
        segs: &[String],
        aliases: &BTreeMap<String, Vec<String>>,
    ) -> Option<(Vec<String>, bool)> {
        let mut abs: Vec<String>;
        let mut rest = segs;
        match segs.first()?.as_str() {
            "crate" => {
                abs = Vec::new();
                rest = &segs[1..];
            }
            "self" => {
                abs = module.to_vec();
                rest = &segs[1..];
            }
            "super" => {
                abs = module.to_vec();
                while rest.first().map(String::as_str) == Some("super") {
                    abs.pop()?;
                    rest = &rest[1..];
                }
            }
            first => {
                let mut child = module.to_vec();
                child.push(first.to_string());
                if self.modules.contains_key(&child) {
                    abs = module.to_vec();
                } else if let Some(target) = aliases.get(first) {
                    abs = target.clone();
                    rest = &segs[1..];
                } else {
                    return None;
                }
            }
        }
        abs.extend(rest.iter().cloned());
        // The longest prefix that is a module.
        (0..=abs.len())
            .rev()
            .map(|n| abs[..n].to_vec())
            .find(|p| self.modules.contains_key(p))
            .map(|p| {
                let whole = p.len() == abs.len();
                (p, whole)
            })
    }
}

fn top(module: &[String]) -> Option<&str> {
    module.first().map(String::as_str)
}

fn layer(name: &str) -> Option<(Group, u8)> {
    LAYERS
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|&(_, g, r)| (g, r))
}

/// Every rule broken in the crate whose sources are in `src`.
fn check(src: &Path) -> Result<Vec<Violation>, String> {
    let tree = load_tree(src)?;
    let mut out = BTreeSet::new();
    // File → (file → first line and path importing it).
    let mut edges: BTreeMap<String, BTreeMap<String, (usize, String)>> = BTreeMap::new();
    for (file, (syntax, module)) in &tree.files {
        let mut c = Collector {
            module: module.clone(),
            refs: Vec::new(),
            stage_impls: Vec::new(),
            kind_definitions: Vec::new(),
            parquet_io: Vec::new(),
        };
        c.visit_file(syntax);
        // `use` items that name a module, so that `name::item` resolves through them.
        let mut aliases = BTreeMap::new();
        for r in &c.refs {
            if let (Some(name), Some((target, true))) = (
                &r.binds,
                tree.resolve(&r.module, &r.segments, &BTreeMap::new()),
            ) {
                aliases.insert(name.clone(), target);
            }
        }
        let here = top(module);
        for r in &c.refs {
            let Some((target, _)) = tree.resolve(&r.module, &r.segments, &aliases) else {
                continue;
            };
            let to_file = &tree.modules[&target].file;
            if to_file == file || module.is_empty() {
                continue;
            }
            // Layers.
            if let (Some(from), Some(to)) = (here, top(&target)) {
                if from != to {
                    match (layer(from), layer(to)) {
                        (None, _) | (_, None) => {
                            let unknown = if layer(from).is_none() { from } else { to };
                            out.insert(Violation {
                                file: file.clone(),
                                line: r.line,
                                what: format!(
                                    "module `{unknown}` has no layer: add it to LAYERS in tests/testsuite/layering.rs and to docs/architecture.md"
                                ),
                            });
                        }
                        (Some((fg, fr)), Some((tg, tr))) => {
                            let crosses = matches!(
                                (fg, tg),
                                (Group::Engine, Group::Science) | (Group::Science, Group::Engine)
                            );
                            if tr >= fr || crosses {
                                let why = if crosses {
                                    "the science and the engine never import each other".to_string()
                                } else {
                                    format!("{from} ({fg:?}) may not import {to} ({tg:?}), a layer at or above it")
                                };
                                out.insert(Violation {
                                    file: file.clone(),
                                    line: r.line,
                                    what: format!("`{}` imports upward: {why}", r.text),
                                });
                            }
                        }
                    }
                }
            }
            // Cycles: a module's own submodules are containment, not imports.
            if !target.starts_with(module) || target.len() == module.len() {
                edges
                    .entry(file.clone())
                    .or_default()
                    .entry(to_file.clone())
                    .or_insert((r.line, r.text.clone()));
            }
        }
        let in_stages = here == Some("stages");
        for &line in &c.stage_impls {
            if !in_stages {
                out.insert(Violation {
                    file: file.clone(),
                    line,
                    what: "`impl Stage` outside src/stages/: every stage kind has its file there"
                        .into(),
                });
            }
        }
        for &line in &c.kind_definitions {
            if file != "stages/mod.rs" && file != "pipeline/mod.rs" {
                out.insert(Violation {
                    file: file.clone(),
                    line,
                    what: "a stage kind is defined outside src/stages/mod.rs (`stages::kind`)"
                        .into(),
                });
            }
        }
        if here
            .and_then(layer)
            .is_some_and(|(g, _)| g == Group::Science)
            && !PARQUET_IN_SCIENCE.iter().any(|(f, _)| f == file)
        {
            for (line, text) in &c.parquet_io {
                out.insert(Violation {
                    file: file.clone(),
                    line: *line,
                    what: format!(
                        "`{text}` in the science: artifacts are read and written by stages (list a real need in PARQUET_IN_SCIENCE)"
                    ),
                });
            }
        }
    }
    for cycle in cycles(&edges) {
        let (file, (line, text)) = {
            let a = &cycle[0];
            let b = &cycle[1 % cycle.len()];
            (a.clone(), edges[a][b].clone())
        };
        let mut names = cycle.clone();
        names.push(cycle[0].clone());
        out.insert(Violation {
            file,
            line,
            what: format!(
                "import cycle {} (this file's `{text}` is one edge)",
                names.join(" → ")
            ),
        });
    }
    Ok(out.into_iter().collect())
}

/// One cycle through each strongly connected component of more than one file (Tarjan), as the
/// list of its files in order.
fn cycles(edges: &BTreeMap<String, BTreeMap<String, (usize, String)>>) -> Vec<Vec<String>> {
    let nodes: BTreeSet<&String> = edges
        .keys()
        .chain(edges.values().flat_map(|m| m.keys()))
        .collect();
    let nodes: Vec<&String> = nodes.into_iter().collect();
    let index_of: BTreeMap<&String, usize> =
        nodes.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let succ: Vec<Vec<usize>> = nodes
        .iter()
        .map(|n| {
            edges
                .get(*n)
                .map(|m| m.keys().map(|k| index_of[k]).collect())
                .unwrap_or_default()
        })
        .collect();
    // Tarjan's algorithm, iteratively.
    let n = nodes.len();
    let (mut index, mut low, mut on_stack) = (vec![usize::MAX; n], vec![0; n], vec![false; n]);
    let (mut stack, mut next, mut comps) = (Vec::new(), 0, Vec::new());
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut work = vec![(root, 0usize)];
        while let Some(&mut (v, ref mut i)) = work.last_mut() {
            if *i == 0 {
                index[v] = next;
                low[v] = next;
                next += 1;
                stack.push(v);
                on_stack[v] = true;
            }
            if *i < succ[v].len() {
                let w = succ[v][*i];
                *i += 1;
                if index[w] == usize::MAX {
                    work.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            work.pop();
            if let Some(&(u, _)) = work.last() {
                low[u] = low[u].min(low[v]);
            }
            if low[v] == index[v] {
                let mut comp = Vec::new();
                while let Some(w) = stack.pop() {
                    on_stack[w] = false;
                    comp.push(w);
                    if w == v {
                        break;
                    }
                }
                if comp.len() > 1 {
                    comps.push(comp);
                }
            }
        }
    }
    // A cycle within each component: walk from its smallest file, staying inside, until a file
    // repeats.
    comps
        .into_iter()
        .map(|comp| {
            let inside: BTreeSet<usize> = comp.iter().copied().collect();
            let start = *comp.iter().min_by_key(|&&i| nodes[i]).unwrap();
            let mut path = vec![start];
            loop {
                let v = *path.last().unwrap();
                let w = *succ[v].iter().find(|w| inside.contains(w)).unwrap();
                if let Some(pos) = path.iter().position(|&p| p == w) {
                    return path[pos..].iter().map(|&i| nodes[i].clone()).collect();
                }
                path.push(w);
            }
        })
        .collect()
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn the_crate_keeps_its_layers_and_has_no_import_cycle() {
    let violations = check(&src_dir()).unwrap();
    assert!(
        violations.is_empty(),
        "{} layering violation(s) (docs/architecture.md says where things go):\n{}",
        violations.len(),
        violations
            .iter()
            .map(|v| format!("  {v}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn every_top_level_module_has_a_layer_and_the_tree_is_read_whole() {
    let tree = load_tree(&src_dir()).unwrap();
    let tops: BTreeSet<&str> = tree.modules.keys().filter_map(|m| top(m)).collect();
    for t in &tops {
        assert!(layer(t).is_some(), "module `{t}` has no layer in LAYERS");
    }
    // Every .rs file under src/ (but the binary's main.rs) is part of the tree.
    let mut on_disk = Vec::new();
    let mut dirs = vec![src_dir()];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                on_disk.push(rel(&src_dir(), &p));
            }
        }
    }
    for f in on_disk {
        assert!(
            f == "main.rs" || tree.files.contains_key(&f),
            "src/{f} is not reached from src/lib.rs"
        );
    }
    for (f, why) in PARQUET_IN_SCIENCE {
        assert!(
            tree.files.contains_key(*f),
            "PARQUET_IN_SCIENCE names src/{f} ({why}), which does not exist"
        );
    }
}

/// A crate in a temporary directory, from (path, contents) pairs.
fn crate_of(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (path, text) in files {
        let p = dir.path().join(path);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    dir
}

#[test]
fn an_upward_import_is_named_with_its_file_and_line() {
    let dir = crate_of(&[
        ("lib.rs", "pub mod network;\npub mod pipeline;\npub mod stages;\n"),
        ("network/mod.rs", "pub mod degrees;\n"),
        (
            "network/degrees.rs",
            "use std::fmt;\n\nuse crate::pipeline::Ctx;\nfn f() { let _ = crate::stages::kind::X; }\n",
        ),
        ("pipeline/mod.rs", "pub struct Ctx;\n"),
        ("stages/mod.rs", "pub mod kind { pub const X: u8 = 0; }\n"),
    ]);
    let v = check(dir.path()).unwrap();
    let text: Vec<String> = v.iter().map(|v| v.to_string()).collect();
    assert_eq!(v.len(), 2, "{text:?}");
    assert!(
        text[0].starts_with("src/network/degrees.rs:3: `crate::pipeline::Ctx` imports upward"),
        "{text:?}"
    );
    assert!(
        text[0].contains("the science and the engine never import each other"),
        "{text:?}"
    );
    assert!(
        text[1].starts_with("src/network/degrees.rs:4: `crate::stages::kind::X` imports upward"),
        "{text:?}"
    );
}

#[test]
fn a_cycle_between_siblings_is_found_but_a_parent_re_export_is_not_one() {
    let dir = crate_of(&[
        ("lib.rs", "pub mod report;\n"),
        (
            "report/mod.rs",
            "pub mod findings;\npub mod render;\npub use render::Table;\npub struct Row;\n",
        ),
        (
            "report/findings.rs",
            "use super::render::fmt_like;\nuse super::Row;\n",
        ),
        (
            "report/render.rs",
            "use super::findings;\npub struct Table;\npub fn fmt_like() {}\n",
        ),
    ]);
    let v = check(dir.path()).unwrap();
    assert_eq!(v.len(), 1, "{v:?}");
    let t = v[0].to_string();
    assert!(t.starts_with("src/report/findings.rs:1: import cycle report/findings.rs → report/render.rs → report/findings.rs"), "{t}");
}

#[test]
fn a_stage_outside_stages_and_parquet_in_the_science_are_named() {
    let dir = crate_of(&[
        ("lib.rs", "pub mod table;\npub mod pipeline;\npub mod sim;\n"),
        ("table.rs", "pub fn read_parquet() {}\n"),
        ("pipeline/mod.rs", "pub trait Stage {}\npub struct StageKind;\n"),
        (
            "sim/mod.rs",
            "struct S;\nimpl crate::pipeline::Stage for S {}\nfn f() { crate::table::read_parquet(); }\n",
        ),
    ]);
    let text: Vec<String> = check(dir.path())
        .unwrap()
        .iter()
        .map(|v| v.to_string())
        .collect();
    assert!(
        text.iter()
            .any(|t| t.starts_with("src/sim/mod.rs:2: `impl Stage` outside src/stages/")),
        "{text:?}"
    );
    assert!(text.iter().any(|t| t.starts_with("src/sim/mod.rs:3: `crate::table::read_parquet` in the science")), "{text:?}");
}

#[test]
fn a_planted_upward_import_in_the_real_tree_fails() {
    // The real sources, with one line added to the network generator's degree statistics.
    let dir = tempfile::tempdir().unwrap();
    let mut dirs = vec![src_dir()];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let to = dir.path().join(rel(&src_dir(), &p));
            if p.is_dir() {
                std::fs::create_dir_all(&to).unwrap();
                dirs.push(p);
            } else {
                std::fs::copy(&p, &to).unwrap();
            }
        }
    }
    let planted = dir.path().join("network/degrees.rs");
    let text = std::fs::read_to_string(&planted).unwrap();
    std::fs::write(
        &planted,
        format!("{text}\n#[allow(unused)]\nuse crate::stages::kind;\n"),
    )
    .unwrap();
    let line = text.lines().count() + 3;
    let v: Vec<String> = check(dir.path())
        .unwrap()
        .iter()
        .map(|v| v.to_string())
        .collect();
    assert_eq!(
        v,
        [format!(
            "src/network/degrees.rs:{line}: `crate::stages::kind` imports upward: network (Science) may not import stages (Stages), a layer at or above it"
        )]
    );
}
