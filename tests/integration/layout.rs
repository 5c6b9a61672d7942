//! The code's layout, checked on the sources: within each crate no two modules import each
//! other, directly or around a loop, and no function outside tests is longer than 100 lines.
//! Both read the Rust sources as text (use paths and brace depth), which is what they are
//! about; a failure names the modules of the loop or the function and its length.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Module loops that are known and left: each is named here with its reason, so a new one
/// fails and an old one that is broken fails too (remove it from the list then).
/// None is left today.
const KNOWN_LOOPS: &[(&str, &[&str], &str)] = &[];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
}

/// The code of a source file before its unit tests, without comments.
fn code_of(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let code = text.split("\n#[cfg(test)]").next().unwrap_or("");
    code.lines()
        .map(|l| match l.find("//") {
            Some(i) if !l[..i].contains('"') => &l[..i],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A file's module path within its crate (`agents::sac` for `agents/sac/mod.rs`).
fn module_of(root: &Path, path: &Path) -> Vec<String> {
    let rel = path.strip_prefix(root).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The paths a file's code names from `crate::`, `super::` or `self::`, as module paths
/// relative to the crate (brace groups expanded one level).
fn named_paths(module: &[String], code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes = code.as_bytes();
    let ident = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let mut i = 0;
    while i < bytes.len() {
        let Some(rest) = code.get(i..) else {
            i += 1;
            continue;
        };
        let kind = ["crate::", "super::", "self::"]
            .into_iter()
            .find(|k| rest.starts_with(k) && (i == 0 || !ident(bytes[i - 1])));
        let Some(kind) = kind else {
            i += 1;
            continue;
        };
        let mut base: Vec<String> = match kind {
            "crate::" => Vec::new(),
            // `super` of a file module and of a `mod.rs` is the parent module.
            "super::" => module[..module.len().saturating_sub(1)].to_vec(),
            _ => module.to_vec(),
        };
        // At the `::` after the keyword; each step reads `::segment` or a `::{…}` group.
        let mut j = i + kind.len() - 2;
        loop {
            if code[j..].starts_with("::{") {
                let close = code[j..].find('}').map_or(code.len(), |c| j + c);
                for item in code[j + 3..close].split(',') {
                    let item = item.trim().split(" as ").next().unwrap_or("").trim();
                    let mut p = base.clone();
                    p.extend(
                        item.split("::")
                            .filter(|s| !s.is_empty() && *s != "self")
                            .map(String::from),
                    );
                    out.push(p);
                }
                j = close;
                break;
            }
            if !code[j..].starts_with("::") {
                out.push(base.clone());
                break;
            }
            j += 2;
            let start = j;
            while j < bytes.len() && ident(bytes[j]) {
                j += 1;
            }
            match &code[start..j] {
                "super" => {
                    base.pop();
                }
                "" => {
                    out.push(base.clone());
                    break;
                }
                seg => base.push(seg.to_string()),
            }
        }
        i = j.max(i + 1);
    }
    out
}

/// Every loop of module imports in the crate at `root`, each as its sorted module names.
fn loops_in(root: &Path) -> Vec<Vec<String>> {
    let mut files = Vec::new();
    sources(root, &mut files);
    let mods: BTreeMap<Vec<String>, PathBuf> = files
        .iter()
        .map(|f| (module_of(root, f), f.clone()))
        .collect();
    // `pub use child::{Name}` in a module file: a path through the parent that names Name
    // reaches the child.
    let reexports = |m: &[String]| -> Vec<(String, String)> {
        let code = code_of(&mods[m]);
        let mut out = Vec::new();
        for line in code.lines().map(str::trim) {
            let Some(rest) = line.strip_prefix("pub use ") else {
                continue;
            };
            let rest = rest.trim_start_matches("self::");
            let Some((child, names)) = rest.split_once("::") else {
                continue;
            };
            for name in names.trim_matches(|c| "{};".contains(c)).split(',') {
                out.push((name.trim().to_string(), child.to_string()));
            }
        }
        out
    };
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (m, path) in &mods {
        for p in named_paths(m, &code_of(path)) {
            let Some(k) = (1..=p.len()).rev().find(|&k| mods.contains_key(&p[..k])) else {
                continue;
            };
            let mut target = p[..k].to_vec();
            if let Some(name) = p.get(k) {
                if let Some((_, child)) = reexports(&target).into_iter().find(|(n, _)| n == name) {
                    let mut t = target.clone();
                    t.push(child);
                    if mods.contains_key(&t) {
                        target = t;
                    }
                }
            }
            // A module's own ancestors are its context, not an import between siblings.
            if target != *m && !m.starts_with(&target) {
                edges.entry(m.clone()).or_default().insert(target);
            }
        }
    }
    // Strongly connected components (Tarjan).
    struct T<'a> {
        edges: &'a BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<Vec<String>, (usize, usize)>,
        stack: Vec<Vec<String>>,
        on: BTreeSet<Vec<String>>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    fn visit(t: &mut T, v: &Vec<String>) {
        t.index.insert(v.clone(), (t.next, t.next));
        t.next += 1;
        t.stack.push(v.clone());
        t.on.insert(v.clone());
        for w in t.edges.get(v).cloned().unwrap_or_default() {
            if !t.index.contains_key(&w) {
                visit(t, &w);
                let low = t.index[v].1.min(t.index[&w].1);
                t.index.get_mut(v).unwrap().1 = low;
            } else if t.on.contains(&w) {
                let low = t.index[v].1.min(t.index[&w].0);
                t.index.get_mut(v).unwrap().1 = low;
            }
        }
        if t.index[v].0 == t.index[v].1 {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(&w);
                let done = w == *v;
                comp.push(w.join("::"));
                if done {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        edges: &edges,
        index: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        next: 0,
        out: Vec::new(),
    };
    for m in mods.keys() {
        if !t.index.contains_key(m) {
            visit(&mut t, m);
        }
    }
    t.out
}

#[test]
fn no_crate_has_a_loop_of_module_imports() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut unexpected = Vec::new();
    for krate in [
        "crates/sim/src",
        "crates/rl/src",
        "crates/lab/src",
        "src",
        "python/src",
    ] {
        for l in loops_in(&root.join(krate)) {
            let known = KNOWN_LOOPS.iter().any(|(k, mods, _)| {
                *k == krate && mods.iter().copied().eq(l.iter().map(String::as_str))
            });
            if !known {
                unexpected.push(format!("{krate}: {}", l.join(" → ")));
            }
        }
        for (k, mods, why) in KNOWN_LOOPS.iter().filter(|(k, ..)| *k == krate) {
            let still = loops_in(&root.join(k))
                .iter()
                .any(|l| mods.iter().copied().eq(l.iter().map(String::as_str)));
            assert!(
                still,
                "{k}: the loop {mods:?} ({why}) is gone: remove it from KNOWN_LOOPS"
            );
        }
    }
    assert!(
        unexpected.is_empty(),
        "module import loops:\n{}",
        unexpected.join("\n")
    );
}

#[test]
fn the_loop_finder_finds_a_loop() {
    let dir = std::env::temp_dir().join(format!("uav-isac-loops-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("lib.rs"), "mod a;\nmod b;\nmod c;\n").unwrap();
    std::fs::write(dir.join("a.rs"), "use super::b::B;\npub struct A;\n").unwrap();
    std::fs::write(dir.join("b.rs"), "use crate::{a::A, c};\npub struct B;\n").unwrap();
    std::fs::write(dir.join("c.rs"), "// use crate::a::A;\npub struct C;\n").unwrap();
    assert_eq!(loops_in(&dir), vec![vec!["a".to_string(), "b".to_string()]]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Functions of more than `limit` lines in a source file's code before its unit tests, as
/// (lines, name, first line). A function runs from its `fn` line to the closing brace at the
/// indentation the line starts at.
fn long_functions(text: &str, limit: usize) -> Vec<(usize, String, usize)> {
    let lines: Vec<&str> = text
        .split("\n#[cfg(test)]")
        .next()
        .unwrap_or("")
        .lines()
        .collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i];
        let t = l.trim_start();
        let decl = [
            "pub fn ",
            "fn ",
            "pub(crate) fn ",
            "pub(super) fn ",
            "const fn ",
            "pub const fn ",
        ]
        .iter()
        .find_map(|p| t.strip_prefix(p));
        let Some(rest) = decl else {
            i += 1;
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let indent = l.len() - t.len();
        let mut j = i;
        while j < lines.len()
            && !lines[j].trim_end().ends_with('{')
            && !lines[j].trim_end().ends_with(';')
        {
            j += 1;
        }
        if j >= lines.len() || lines[j].trim_end().ends_with(';') {
            i = j + 1;
            continue;
        }
        let close = format!("{}}}", " ".repeat(indent));
        let end = (j + 1..lines.len())
            .find(|&k| {
                lines[k].starts_with(&close)
                    && lines[k].len() - lines[k].trim_start().len() == indent
            })
            .unwrap_or(lines.len() - 1);
        if end - i + 1 > limit {
            out.push((end - i + 1, name, i + 1));
        }
        i = end + 1;
    }
    out
}

#[test]
fn no_function_outside_tests_is_longer_than_100_lines() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in [
        "src",
        "crates/sim/src",
        "crates/rl/src",
        "crates/lab/src",
        "python/src",
    ] {
        sources(&root.join(dir), &mut files);
    }
    let mut long = Vec::new();
    for f in &files {
        for (n, name, line) in long_functions(&std::fs::read_to_string(f).unwrap(), 100) {
            let rel = f.strip_prefix(root).unwrap().display();
            long.push(format!("{rel}:{line}: {name} has {n} lines"));
        }
    }
    assert!(
        long.is_empty(),
        "functions over 100 lines:\n{}",
        long.join("\n")
    );
    let sample = format!(
        "fn short() {{\n}}\n\nfn long() {{\n{}}}\n",
        "    x();\n".repeat(120)
    );
    assert_eq!(
        long_functions(&sample, 100),
        vec![(122, "long".to_string(), 4)]
    );
}
