//! The docs-drift test: every generated table in README.md and docs/REPRODUCTION.md equals
//! what `uav-isac docs` makes of the committed results.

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
    check("README.md", 2);
}

#[test]
fn reproduction_tables_match_the_results() {
    check("docs/REPRODUCTION.md", 5);
}
