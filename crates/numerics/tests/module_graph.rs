//! The module graph of the crate documentation is that of the sources, and
//! the sources' `use crate::...` form no cycle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type Graph = BTreeMap<String, BTreeSet<String>>;

/// The modules a `use crate::...` line names (first path segment; a braced
/// list directly after `crate::` counts each item).
fn imported_modules(line: &str) -> Vec<String> {
    let Some(rest) = line.trim_start().strip_prefix("use crate::") else {
        return Vec::new();
    };
    let names: Vec<&str> = match rest.strip_prefix('{') {
        Some(list) => list.split([',', '}']).collect(),
        None => vec![rest],
    };
    names
        .iter()
        .map(|n| {
            n.trim()
                .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                .next()
                .unwrap_or("")
                .to_string()
        })
        .filter(|n| !n.is_empty())
        .collect()
}

/// Each source file's imports outside (`tests = false`) or including its
/// `#[cfg(test)] mod tests`.
fn source_graph(tests: bool) -> Graph {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut graph = Graph::new();
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        let module = path.file_stem().unwrap().to_string_lossy().to_string();
        if module == "lib" || module == "test_systems" {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let code = match (tests, text.find("#[cfg(test)]\nmod tests")) {
            (false, Some(at)) => &text[..at],
            _ => &text[..],
        };
        let imports = code.lines().flat_map(imported_modules).collect();
        graph.insert(module, imports);
    }
    graph
}

/// The `name -> a, b` lines of the crate documentation's graph, in order.
fn documented_lines() -> Vec<(String, BTreeSet<String>)> {
    let lib = include_str!("../src/lib.rs");
    lib.lines()
        .filter_map(|l| l.strip_prefix("//! "))
        .filter_map(|l| {
            l.split_once(" -> ")
                .or_else(|| l.strip_suffix(" ->").map(|m| (m, "")))
        })
        .map(|(module, imports)| {
            let imports = imports
                .split(',')
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect();
            (module.trim().to_string(), imports)
        })
        .collect()
}

fn documented_graph() -> Graph {
    documented_lines().into_iter().collect()
}

/// A cycle of `graph` if it has one (depth-first search).
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    fn visit(
        m: &str,
        graph: &Graph,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == m) {
            return Some(path[at..].to_vec());
        }
        if done.contains(m) {
            return None;
        }
        path.push(m.to_string());
        for next in graph.get(m).into_iter().flatten() {
            if let Some(cycle) = visit(next, graph, path, done) {
                return Some(cycle);
            }
        }
        path.pop();
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|m| visit(m, graph, &mut Vec::new(), &mut done))
}

#[test]
fn the_documented_module_graph_is_that_of_the_sources() {
    assert_eq!(documented_graph(), source_graph(false));
}

#[test]
fn every_module_imports_only_modules_documented_below_it() {
    let lines = documented_lines();
    let position = |m: &str| lines.iter().position(|(name, _)| name == m);
    for (at, (module, imports)) in lines.iter().enumerate() {
        for import in imports {
            let below = position(import).is_some_and(|p| p > at);
            assert!(below, "{module} imports {import}, not listed below it");
        }
    }
}

#[test]
fn no_module_cycle_even_with_the_tests() {
    let graph = source_graph(true);
    assert!(graph.contains_key("dispatch") && graph.contains_key("control"));
    assert_eq!(find_cycle(&graph), None);
}

#[test]
fn a_cycle_would_be_found() {
    let mut graph = source_graph(false);
    graph.get_mut("system").unwrap().insert("dispatch".into());
    assert!(find_cycle(&graph).is_some());
    assert_eq!(imported_modules("use crate::{a, b::C};"), ["a", "b"]);
}
