//! No import cycle among the top-level modules of `src/`, and the GPU path is a leaf.
//!
//! How: every `src/**/*.rs` is read with its comments dropped; each path that starts at the
//! crate root (`crate::x`, `use crate::{x, y::z}`, `tcvt::x` in the binary's `src/cli/`,
//! and `super::` chains that climb out of a top-level module) names a top-level module
//! `x` (a root re-export such as `crate::Design` counts for the module it comes from,
//! read from `src/lib.rs`). That gives the graph of top-level modules; a depth-first
//! search fails on the first cycle and names it. The edges are printed (`--nocapture`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Graph = BTreeMap<String, BTreeSet<String>>;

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

/// The text with `//` comments (doc comments included) and string literals blanked, so
/// paths in prose or messages do not count.
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    let mut in_str = false;
    while let Some(c) = chars.next() {
        if in_str {
            match c {
                '\\' => {
                    chars.next();
                }
                '"' => {
                    in_str = false;
                    out.push('"');
                }
                '\n' => out.push('\n'),
                _ => {}
            }
            continue;
        }
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            '"' => {
                in_str = true;
                out.push('"');
            }
            // A char literal such as '"' must not open a string.
            '\'' => {
                let rest: String = chars.clone().take(3).collect();
                if rest.starts_with("\"'") || rest.starts_with("\\\"'") {
                    let n = if rest.starts_with('\\') { 3 } else { 2 };
                    for _ in 0..n {
                        chars.next();
                    }
                    out.push_str("' '");
                } else {
                    out.push(c);
                }
            }
            _ => out.push(c),
        }
    }
    out
}

fn ident_at(s: &str) -> Option<&str> {
    let end = s
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    (end > 0).then(|| &s[..end])
}

/// The first segments of a `use` tree body after `root::`: `x::..` gives x, `{x, y::z}`
/// gives x and y.
fn first_segments(after: &str) -> Vec<String> {
    let after = after.trim_start();
    if let Some(body) = after.strip_prefix('{') {
        let mut depth = 0usize;
        let mut item = String::new();
        let mut out = Vec::new();
        for c in body.chars() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => break,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    out.extend(ident_at(item.trim()).map(str::to_string));
                    item.clear();
                    continue;
                }
                _ => {}
            }
            if depth == 0 {
                item.push(c);
            }
        }
        out.extend(ident_at(item.trim()).map(str::to_string));
        return out;
    }
    ident_at(after).map(str::to_string).into_iter().collect()
}

/// Root-level names of the library (`pub use design::Design;` → Design → design).
fn root_reexports(lib: &str) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    for line in code_only(lib).lines() {
        let Some(rest) = line.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some(module) = ident_at(rest) else { continue };
        let tail = rest[module.len()..].trim_start_matches("::");
        let names: Vec<String> = if tail.starts_with('{') {
            tail.trim_matches(|c| c == '{' || c == '}' || c == ';')
                .split(',')
                .filter_map(|n| ident_at(n.trim().rsplit("::").next().unwrap_or("")).map(str::to_string))
                .collect()
        } else {
            ident_at(tail.trim_end_matches(';').rsplit("::").next().unwrap_or(""))
                .map(str::to_string)
                .into_iter()
                .collect()
        };
        for n in names {
            map.insert(n, module.to_string());
        }
    }
    map
}

/// The top-level modules: the `mod x;` lines of `src/lib.rs` and `src/main.rs`.
fn top_modules(src: &Path) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for root in ["lib.rs", "main.rs"] {
        let text = code_only(&std::fs::read_to_string(src.join(root)).unwrap());
        for line in text.lines() {
            let line = line.trim();
            let rest = line
                .strip_prefix("pub mod ")
                .or_else(|| line.strip_prefix("mod "));
            if let Some(name) = rest.and_then(|r| r.strip_suffix(';')) {
                out.insert(name.trim().to_string());
            }
        }
    }
    out
}

/// Every top-level module a file names. `module` is the file's path of modules from the
/// root (`["gpu", "layout"]`); `roots` are the prefixes that mean "the library root".
fn deps_of(code: &str, module: &[String], roots: &[&str]) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let bytes = code.as_bytes();
    let boundary = |i: usize| {
        i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_' || bytes[i - 1] == b':')
    };
    for root in roots {
        let pat = format!("{root}::");
        let mut from = 0;
        while let Some(k) = code[from..].find(&pat) {
            let i = from + k;
            from = i + pat.len();
            if boundary(i) {
                out.extend(first_segments(&code[from..]));
            }
        }
    }
    // super:: chains that climb to the root.
    let mut from = 0;
    while let Some(k) = code[from..].find("super::") {
        let i = from + k;
        from = i + 1;
        if !boundary(i) {
            continue;
        }
        let mut rest = &code[i..];
        let mut ups = 0;
        while let Some(r) = rest.strip_prefix("super::") {
            ups += 1;
            rest = r;
        }
        from = i + 7 * ups;
        if ups >= module.len() {
            out.extend(first_segments(rest));
        }
    }
    out
}

/// The graph of top-level modules: the library's from `crate::`, the binary's `cli` from
/// `tcvt::` (it is `crate::cli` of the binary).
fn module_graph(src: &Path) -> Graph {
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let reexports = root_reexports(&lib);
    let tops = top_modules(src);
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut graph = Graph::new();
    for f in files {
        let rel = f.strip_prefix(src).unwrap();
        let mut parts: Vec<String> = rel
            .with_extension("")
            .iter()
            .map(|p| p.to_string_lossy().into_owned())
            .collect();
        if parts.last().is_some_and(|p| p == "mod") {
            parts.pop();
        }
        if parts.len() == 1 && (parts[0] == "lib" || parts[0] == "main") {
            continue; // the roots themselves
        }
        let top = parts[0].clone();
        let roots: &[&str] = if top == "cli" {
            &["crate", "tcvt"]
        } else {
            &["crate"]
        };
        let code = code_only(&std::fs::read_to_string(&f).unwrap());
        let node = graph.entry(top.clone()).or_default();
        for d in deps_of(&code, &parts, roots) {
            let d = reexports.get(&d).cloned().unwrap_or(d);
            // A name that is no top-level module is an item of the root or came from an
            // inline module's `super::` (e.g. `mod tests { use super::x; }`): not an edge.
            if d != top && tops.contains(&d) {
                node.insert(d);
            }
        }
    }
    graph
}

/// The first cycle a depth-first search meets, as a path `a → b → … → a`.
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        Open,
        Done,
    }
    fn visit(
        n: &str,
        g: &Graph,
        marks: &mut BTreeMap<String, Mark>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        match marks.get(n) {
            Some(Mark::Done) => return None,
            Some(Mark::Open) => {
                let start = stack.iter().position(|s| s == n).unwrap_or(0);
                let mut cycle = stack[start..].to_vec();
                cycle.push(n.to_string());
                return Some(cycle);
            }
            None => {}
        }
        marks.insert(n.to_string(), Mark::Open);
        stack.push(n.to_string());
        for m in g.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, g, marks, stack) {
                return Some(c);
            }
        }
        stack.pop();
        marks.insert(n.to_string(), Mark::Done);
        None
    }
    let mut marks = BTreeMap::new();
    for n in graph.keys() {
        if let Some(c) = visit(n, graph, &mut marks, &mut Vec::new()) {
            return Some(c);
        }
    }
    None
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn no_import_cycle_among_top_level_modules() {
    let graph = module_graph(&src());
    for (n, deps) in &graph {
        eprintln!("{n} -> {}", deps.iter().cloned().collect::<Vec<_>>().join(", "));
    }
    assert!(graph.len() >= 8, "too few modules scanned: {graph:?}");
    // The scan must see the edges every reader knows exist, or it proves nothing.
    for (a, b) in [
        ("cli", "batch"),
        ("sweep", "batch"),
        ("vehicle", "batch"),
        ("batch", "gpu"),
        ("gpu", "physics"),
    ] {
        assert!(
            graph.get(a).is_some_and(|d| d.contains(b)),
            "scan missed {a} -> {b}: {graph:?}"
        );
    }
    if let Some(c) = find_cycle(&graph) {
        panic!("import cycle among src/ modules: {}", c.join(" -> "));
    }
}

#[test]
fn gpu_is_a_leaf_and_the_batch_sits_below_its_callers() {
    let graph = module_graph(&src());
    let none = BTreeSet::new();
    let gpu = graph.get("gpu").unwrap_or(&none);
    for above in ["batch", "sweep", "vehicle", "cli", "output"] {
        assert!(!gpu.contains(above), "gpu depends on {above}: {gpu:?}");
    }
    let batch = graph.get("batch").unwrap_or(&none);
    for above in ["sweep", "vehicle", "cli"] {
        assert!(!batch.contains(above), "batch depends on {above}: {batch:?}");
    }
    // sweep and vehicle may depend on each other one way only (a cycle test would catch
    // both ways; this names it).
    let sv = graph.get("sweep").is_some_and(|d| d.contains("vehicle"));
    let vs = graph.get("vehicle").is_some_and(|d| d.contains("sweep"));
    assert!(!(sv && vs), "sweep and vehicle depend on each other");
}

#[test]
fn the_scan_and_the_cycle_search_work_on_known_input() {
    let code = code_only(
        "use crate::{batch::Job, gpu};\n// use crate::cli;\nlet s = \"crate::output\";\nfn f() { crate::physics::solve(); super::super::design::X; }\n",
    );
    let deps = deps_of(&code, &["sweep".into(), "runner".into()], &["crate"]);
    let want: BTreeSet<String> = ["batch", "gpu", "physics", "design"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(deps, want);
    // super:: inside the module stays inside it.
    assert!(deps_of(
        "use super::layout::X;",
        &["gpu".into(), "mod2".into()],
        &["crate"]
    )
    .is_empty());
    let mut g = Graph::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    assert_eq!(find_cycle(&g), None);
    g.entry("c".into()).or_default().insert("a".into());
    assert_eq!(
        find_cycle(&g),
        Some(vec!["a".to_string(), "b".into(), "c".into(), "a".into()])
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("lib.rs"), "pub mod a;\nmod b; // c\n").unwrap();
    std::fs::write(dir.path().join("main.rs"), "mod cli;\n").unwrap();
    let tops: Vec<String> = top_modules(dir.path()).into_iter().collect();
    assert_eq!(tops, ["a", "b", "cli"]);
    let re = root_reexports(
        "pub mod design;\npub use design::Design;\npub use physics::{CavityResult, Status};\n",
    );
    assert_eq!(re.get("Design").map(String::as_str), Some("design"));
    assert_eq!(re.get("Status").map(String::as_str), Some("physics"));
}
