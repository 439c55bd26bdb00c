//! The core's module dependencies, read from the source, against the table
//! in ARCHITECTURE.md ("Who may depend on whom").
//!
//! An edge `a → b` is any `crate::b` path in non-test, non-comment code of a
//! file under `src/a` (or `src/a.rs`). The test fails on an edge the table
//! does not allow, on a table row that names no module, on a module without
//! a row, and on any cycle (at the level of top-level modules, and of files).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without comments and without its test modules.
fn code_of(path: &Path) -> String {
    let name = path.file_name().unwrap().to_str().unwrap();
    if name == "tests.rs" || name == "testutil.rs" {
        return String::new();
    }
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = String::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]") {
            // `#[cfg(test)] mod x;` or `#[cfg(test)] mod x { … }` up to the
            // closing brace at the same indentation.
            let indent = line.len() - t.len();
            let Some(next) = lines.next() else { break };
            if next.trim_end().ends_with('{') {
                for l in lines.by_ref() {
                    let lt = l.trim_start();
                    if l.len() - lt.len() == indent && lt.starts_with('}') {
                        break;
                    }
                }
            }
            continue;
        }
        if t.starts_with("//") {
            continue;
        }
        let code = match line.find("//") {
            Some(i) if !line[..i].contains('"') => &line[..i],
            _ => line,
        };
        out.push_str(code);
        out.push('\n');
    }
    out
}

/// Module path of a file relative to `src`: `mesh/regions.rs` → ["mesh",
/// "regions"], `mesh/mod.rs` → ["mesh"], `lib.rs` → [].
fn module_of(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_str().unwrap().trim_end_matches(".rs").to_string())
        .collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    parts
}

/// `crate::a::b::c` paths in `code`, as segment lists.
fn crate_paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().last();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // e.g. `swathplan_crate::`
        }
        let mut segs = Vec::new();
        let mut s = rest;
        loop {
            let end = s
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(s.len());
            if end == 0 {
                break;
            }
            segs.push(s[..end].to_string());
            s = &s[end..];
            if let Some(t) = s.strip_prefix("::") {
                s = t;
            } else {
                break;
            }
        }
        out.push(segs);
    }
    out
}

struct Tree {
    /// file module path → (top-level module, code)
    files: BTreeMap<Vec<String>, String>,
}

impl Tree {
    fn read() -> Tree {
        let mut paths = Vec::new();
        rust_files(&src_dir(), &mut paths);
        let files = paths
            .iter()
            .map(|p| (module_of(p.strip_prefix(src_dir()).unwrap()), code_of(p)))
            .collect();
        Tree { files }
    }

    fn top_modules(&self) -> BTreeSet<String> {
        self.files
            .keys()
            .filter_map(|m| m.first().cloned())
            .collect()
    }

    /// The longest file module that `path` names (a path may end in an item).
    fn resolve(&self, path: &[String]) -> Option<Vec<String>> {
        (1..=path.len())
            .rev()
            .map(|n| path[..n].to_vec())
            .find(|m| self.files.contains_key(m))
    }

    /// File-level edges (from, to), self-edges and edges into `lib` dropped.
    fn file_edges(&self) -> BTreeSet<(Vec<String>, Vec<String>)> {
        let mut out = BTreeSet::new();
        for (m, code) in &self.files {
            for p in crate_paths(code) {
                if let Some(t) = self.resolve(&p) {
                    if &t != m && !t.is_empty() {
                        out.insert((m.clone(), t));
                    }
                }
            }
        }
        out
    }

    fn top_edges(&self) -> BTreeSet<(String, String)> {
        self.file_edges()
            .into_iter()
            .filter(|(a, b)| !a.is_empty() && a[0] != b[0])
            .map(|(a, b)| (a[0].clone(), b[0].clone()))
            .collect()
    }
}

/// The allowed-dependency table of ARCHITECTURE.md: module → may use.
fn allowed_table(modules: &BTreeSet<String>) -> BTreeMap<String, BTreeSet<String>> {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../ARCHITECTURE.md"),
    )
    .unwrap();
    let start = text
        .find("## Who may depend on whom")
        .expect("ARCHITECTURE.md has a 'Who may depend on whom' section");
    let section = &text[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
    let mut table = BTreeMap::new();
    for line in section.lines().filter(|l| l.starts_with("| `")) {
        let cols: Vec<&str> = line.split('|').map(str::trim).collect();
        let name = cols[1].trim_matches('`').to_string();
        assert!(
            modules.contains(&name),
            "ARCHITECTURE.md names `{name}`, which is not a module of crate/core/src"
        );
        let uses: BTreeSet<String> = cols[2]
            .split('`')
            .skip(1)
            .step_by(2)
            .filter(|w| modules.contains(*w))
            .map(str::to_string)
            .collect();
        assert!(
            table.insert(name.clone(), uses).is_none(),
            "ARCHITECTURE.md has two rows for `{name}`"
        );
    }
    table
}

/// A cycle in a directed graph, if there is one (iterative DFS).
fn find_cycle<N: Ord + Clone>(edges: &BTreeSet<(N, N)>) -> Option<Vec<N>> {
    let mut adj: BTreeMap<&N, Vec<&N>> = BTreeMap::new();
    for (a, b) in edges {
        adj.entry(a).or_default().push(b);
        adj.entry(b).or_default();
    }
    // 0 = new, 1 = on the stack, 2 = done
    let mut state: BTreeMap<&N, u8> = adj.keys().map(|k| (*k, 0)).collect();
    for &root in adj.keys() {
        if state[root] != 0 {
            continue;
        }
        let mut stack: Vec<(&N, usize)> = vec![(root, 0)];
        state.insert(root, 1);
        while let Some((n, i)) = stack.pop() {
            if let Some(&next) = adj[n].get(i) {
                stack.push((n, i + 1));
                match state[next] {
                    0 => {
                        state.insert(next, 1);
                        stack.push((next, 0));
                    }
                    1 => {
                        let from = stack.iter().position(|(m, _)| *m == next).unwrap();
                        let mut cycle: Vec<N> =
                            stack[from..].iter().map(|(m, _)| (*m).clone()).collect();
                        cycle.push(next.clone());
                        return Some(cycle);
                    }
                    _ => {}
                }
            } else {
                state.insert(n, 2);
            }
        }
    }
    None
}

#[test]
fn module_edges_are_the_ones_architecture_md_allows() {
    let tree = Tree::read();
    let modules = tree.top_modules();
    let table = allowed_table(&modules);
    let missing: Vec<_> = modules.iter().filter(|m| !table.contains_key(*m)).collect();
    assert!(
        missing.is_empty(),
        "modules without a row in ARCHITECTURE.md's dependency table: {missing:?}"
    );
    let bad: Vec<String> = tree
        .top_edges()
        .into_iter()
        .filter(|(a, b)| !table[a].contains(b))
        .map(|(a, b)| format!("{a} → {b}"))
        .collect();
    assert!(
        bad.is_empty(),
        "edges ARCHITECTURE.md does not allow (fix the code or the table): {bad:?}"
    );
}

#[test]
fn no_import_cycle_between_modules() {
    let tree = Tree::read();
    if let Some(c) = find_cycle(&tree.top_edges()) {
        panic!("module cycle: {}", c.join(" → "));
    }
}

#[test]
fn no_import_cycle_between_files() {
    let tree = Tree::read();
    if let Some(c) = find_cycle(&tree.file_edges()) {
        let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
        panic!("file cycle: {}", names.join(" → "));
    }
}

#[test]
fn the_reader_sees_edges_and_cycles() {
    // The parser and the cycle finder on known input, so the tests above
    // cannot pass by reading nothing.
    let p =
        crate_paths("use crate::mesh::{Mesh, NONE};\nlet x = crate::config::sensor::swath(1.0);");
    assert_eq!(p[0], ["mesh"]);
    assert_eq!(p[1], ["config", "sensor", "swath"]);
    let e: BTreeSet<(u8, u8)> = [(1, 2), (2, 3), (3, 1)].into_iter().collect();
    assert!(find_cycle(&e).is_some());
    let e: BTreeSet<(u8, u8)> = [(1, 2), (2, 3), (1, 3)].into_iter().collect();
    assert!(find_cycle(&e).is_none());
    let tree = Tree::read();
    assert!(tree.top_edges().len() > 10, "too few edges read from src");
    assert!(tree.top_modules().contains("mesh"));
}

/// `cargo test -p swathplan-core --test architecture -- --ignored --nocapture`
/// prints the module graph as the source has it, to update the table from.
#[test]
#[ignore]
fn print_module_graph() {
    let tree = Tree::read();
    let mut by: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (a, b) in tree.top_edges() {
        by.entry(a).or_default().insert(b);
    }
    for m in tree.top_modules() {
        let uses: Vec<String> = by
            .get(&m)
            .into_iter()
            .flatten()
            .map(|u| format!("`{u}`"))
            .collect();
        println!(
            "| `{m}` | {} |",
            if uses.is_empty() {
                "—".into()
            } else {
                uses.join(", ")
            }
        );
    }
}
