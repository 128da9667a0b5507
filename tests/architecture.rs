//! The shape of the library's source: the import graph of `src/` (files as nodes, `crate::`
//! and `super::` paths as edges) has no circle of any length, and no file imports the module
//! above it (a parent's re-exports are for users, not for its own children).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Every library file of `src/` (not the binaries) as its module path, with its text.
fn modules() -> BTreeMap<String, String> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut modules = BTreeMap::new();
    let mut stack = vec![src.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                if path != src.join("bin") {
                    stack.push(path);
                }
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let relative = path.strip_prefix(&src).unwrap().with_extension("");
            let mut parts: Vec<String> = relative
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
                parts.pop();
            }
            modules.insert(parts.join("::"), std::fs::read_to_string(&path).unwrap());
        }
    }
    modules
}

/// The file a path names: its longest prefix that is a module of `modules`.
fn resolve(modules: &BTreeMap<String, String>, path: &str) -> Option<String> {
    let parts: Vec<&str> = path.split("::").collect();
    (0..=parts.len())
        .rev()
        .map(|k| parts[..k].join("::"))
        .find(|m| modules.contains_key(m))
}

/// Identifier paths that follow `prefix` in `text` (`crate::render::view` after "crate::").
fn paths_after<'a>(text: &'a str, prefix: &'a str) -> impl Iterator<Item = String> + 'a {
    text.match_indices(prefix).filter_map(move |(at, _)| {
        let before = text[..at].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            return None;
        }
        let rest = &text[at + prefix.len()..];
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .unwrap_or(rest.len());
        Some(rest[..end].trim_end_matches(':').to_owned())
    })
}

/// Edges (importer, imported) between distinct files. `super::` outside a `mod tests` block
/// names the parent module.
fn edges(modules: &BTreeMap<String, String>) -> BTreeSet<(String, String)> {
    let mut edges = BTreeSet::new();
    for (module, text) in modules {
        let code = text.split("#[cfg(test)]").next().unwrap_or(text);
        for path in paths_after(code, "crate::") {
            if let Some(target) = resolve(modules, &path) {
                if &target != module {
                    edges.insert((module.clone(), target));
                }
            }
        }
        if code.contains("use super::") {
            let parent = module.rsplit_once("::").map_or("", |(p, _)| p);
            edges.insert((module.clone(), parent.to_owned()));
        }
    }
    edges
}

/// The strongly connected components with more than one file (Tarjan's algorithm): each is a
/// circle of imports, of whatever length.
fn circles(edges: &BTreeSet<(String, String)>) -> Vec<Vec<String>> {
    struct Walk<'a> {
        next: BTreeMap<&'a str, Vec<&'a str>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        found: Vec<Vec<String>>,
    }
    impl<'a> Walk<'a> {
        fn visit(&mut self, v: &'a str) {
            let i = self.index.len();
            self.index.insert(v, i);
            self.low.insert(v, i);
            self.stack.push(v);
            self.on_stack.insert(v);
            for w in self.next.get(v).cloned().unwrap_or_default() {
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let low = self.low[v].min(self.low[w]);
                    self.low.insert(v, low);
                } else if self.on_stack.contains(w) {
                    let low = self.low[v].min(self.index[w]);
                    self.low.insert(v, low);
                }
            }
            if self.low[v] == self.index[v] {
                let mut component = Vec::new();
                while let Some(w) = self.stack.pop() {
                    self.on_stack.remove(w);
                    component.push(w.to_owned());
                    if w == v {
                        break;
                    }
                }
                if component.len() > 1 {
                    component.sort();
                    self.found.push(component);
                }
            }
        }
    }
    let mut walk = Walk {
        next: BTreeMap::new(),
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for (a, b) in edges {
        walk.next.entry(a).or_default().push(b);
    }
    let nodes: Vec<&str> = walk.next.keys().copied().collect();
    for v in nodes {
        if !walk.index.contains_key(v) {
            walk.visit(v);
        }
    }
    walk.found
}

#[test]
fn the_import_graph_has_no_circle_and_no_import_up() {
    let modules = modules();
    assert!(modules.contains_key("render::view"), "{:?}", modules.keys());
    let edges = edges(&modules);
    assert!(edges.len() > 100, "only {} imports found", edges.len());
    let circles = circles(&edges);
    assert!(circles.is_empty(), "import circles: {circles:?}");
    let up: Vec<_> = edges
        .iter()
        .filter(|(a, b)| a.starts_with(&format!("{b}::")) && !b.is_empty())
        .collect();
    assert!(
        up.is_empty(),
        "files importing the module above them: {up:?}"
    );
}

#[test]
fn the_circle_search_finds_long_circles() {
    let edge = |a: &str, b: &str| (a.to_owned(), b.to_owned());
    let edges = BTreeSet::from([
        edge("a", "b"),
        edge("b", "c"),
        edge("c", "a"),
        edge("c", "d"),
    ]);
    assert_eq!(circles(&edges), vec![vec!["a", "b", "c"]]);
    let acyclic = BTreeSet::from([edge("a", "b"), edge("b", "c"), edge("a", "c")]);
    assert!(circles(&acyclic).is_empty());
}
