//! The docs-drift test: every generated table in README.md, docs/REPRODUCTION.md,
//! docs/LEARNING.md, docs/MODEL.md and docs/USAGE.md equals what `uav-isac docs` makes of the committed
//! results and of the code's own tables.

use std::path::Path;

use uav_isac::docs::{refresh, BEGIN};

fn check(file: &str, min_tables: usize) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join(file)).unwrap();
    let markers = text.lines().filter(|l| l.starts_with(BEGIN)).count();
    assert!(
        markers >= min_tables,
        "{file}: {markers} generated tables, expected at least {min_tables}"
    );
    let (_, changed) = refresh(&text, file, &root.join("results")).unwrap();
    assert!(
        changed.is_empty(),
        "{file}: generated tables at lines {changed:?} differ from the committed results; \
         run `uav-isac docs`"
    );
}

#[test]
fn readme_tables_match_the_results() {
    check("README.md", 1);
}

#[test]
fn reproduction_tables_match_the_results() {
    check("docs/REPRODUCTION.md", 5);
}

#[test]
fn model_tables_match_the_code() {
    check("docs/MODEL.md", 1);
}

#[test]
fn usage_tables_match_the_code() {
    check("docs/USAGE.md", 2);
}

#[test]
fn learning_tables_match_the_results() {
    check("docs/LEARNING.md", 4);
}

/// Every relative link and image of the README and the docs pages points at a file that
/// exists.
#[test]
fn relative_links_resolve() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages = vec![root.join("README.md")];
    for e in std::fs::read_dir(root.join("docs")).unwrap().flatten() {
        if e.path().extension().is_some_and(|x| x == "md") {
            pages.push(e.path());
        }
    }
    for page in pages {
        let text = std::fs::read_to_string(&page).unwrap();
        for (i, line) in text.lines().enumerate() {
            let links = line.split("](").skip(1).map(|p| p.split(')').next());
            let images = line.split("src=\"").skip(1).map(|p| p.split('"').next());
            for target in links.chain(images) {
                let target = target.unwrap_or_default();
                let target = target.split('#').next().unwrap_or_default();
                let target = target.split(' ').next().unwrap_or_default();
                if target.is_empty() || target.contains("://") {
                    continue;
                }
                let path = page.parent().unwrap().join(target);
                assert!(
                    path.exists(),
                    "{}:{}: link to {target} does not resolve",
                    page.display(),
                    i + 1
                );
            }
        }
    }
}

/// The README stays a first screen and a tour: at most 200 lines.
#[test]
fn readme_is_short() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let n = std::fs::read_to_string(root.join("README.md"))
        .unwrap()
        .lines()
        .count();
    assert!(n <= 200, "README.md has {n} lines (at most 200)");
}

/// The report reads from its top: its first section is the verdicts, a table of contents
/// follows, and no section (down to `###`) is longer than 300 lines.
#[test]
fn reproduction_opens_with_its_verdicts_and_has_short_sections() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("docs/REPRODUCTION.md")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let heads: Vec<(usize, &str)> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| l.starts_with("## ") || l.starts_with("### "))
        .map(|(i, l)| (i, *l))
        .collect();
    assert_eq!(
        heads.first().map(|h| h.1),
        Some("## Verdicts"),
        "the first section"
    );
    assert_eq!(
        heads.get(1).map(|h| h.1),
        Some("## Contents"),
        "the second section"
    );
    let ends = heads.iter().skip(1).map(|h| h.0).chain([lines.len()]);
    for ((start, head), end) in heads.iter().zip(ends) {
        assert!(
            end - start <= 300,
            "docs/REPRODUCTION.md: `{head}` (line {}) has {} lines (at most 300)",
            start + 1,
            end - start
        );
    }
}
