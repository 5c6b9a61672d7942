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
