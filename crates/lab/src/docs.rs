//! Tables in the Markdown documentation generated from the committed results, so that the
//! numbers a reader sees in README.md and docs/REPRODUCTION.md cannot drift from `results/`.
//!
//! A generated table sits between a marker line that says what to generate and an end line:
//!
//! ```text
//! <!-- table: aoi sigma_req sigma_req_m -->
//! | scheme | ... |
//! <!-- /table -->
//! ```
//!
//! Kinds: `aoi SWEEP PARAM [NAME=VALUE,...]` is `uav-isac summary SWEEP --param PARAM` (mean
//! AoI ± 95 % CI per scheme and value of PARAM, from `results/SWEEP.parquet`), optionally on the
//! rows where every NAME equals VALUE; `aoi-by SWEEP PARAM COL,... NAME=VALUE,...` is the
//! same with a row per combination of the COL values (e.g. a baseline's readings) instead of
//! per scheme; `seeds SWEEP PARAM VALUE` is a training-seed replication at the point
//! PARAM = VALUE (mean over seeds and each seed's); `paired SWEEP PARAM A B [NAME=VALUE,...]` is scheme
//! A's AoI minus scheme B's on the same evaluation episodes, per value of PARAM, with its 95 %
//! interval, optionally on the rows where every NAME equals VALUE; `paired-by SWEEP PARAM COL
//! A B [NAME=VALUE,...]` is the same between two values of column COL (a scheme's setting) on
//! the same episodes; `gap SWEEP PARAM` is the
//! sandwich [bound, best known policy] and every scheme's AoI minus the lower bound's on the
//! same episodes, with its share of the scheme's distance to the floor 1 and its excess over
//! the best known policy; `sandwich SWEEP PARAM` its first three rows; `best SWEEP PARAM,...
//! [NAME=VALUE,...]` is, per point, the best learned scheme against the best baseline, paired,
//! with which of them wins; `keep-best SWEEP PARAM,...`
//! is, per learned scheme and point, the validation AoI of the final policy beside the one
//! keep-best returned and how many runs kept their first validated policy (from
//! `results/SWEEP_curves.parquet`); `holdout SWEEP PARAM,...` is, per learned scheme and point
//! (the PARAM columns), the held-out AoI of each training's returned and final policy and
//! their paired difference, and each one's paired difference to the best baseline judged on
//! the same episodes (from `results/SWEEP_holdout.parquet`); `observation` is the observation's feature table
//! (`uav_isac_sim::env::observation::FEATURES`, which `observe()` and the bounds also read);
//! `learn BUDGETS FILE...` is the
//! time-to-quality table of `bench learn --out` files (`BUDGETS` in core-seconds, comma
//! separated; paths relative to the results directory), with KF-RAND's and KF-GREEDY's levels
//! at each point.
//! `uav-isac docs` rewrites the lines between the markers; `--check` and the docs-drift test
//! fail when they differ from what the tables give.

use std::path::Path;

use crate::error::{Error, Result};
use crate::learn_bench::{budget_table, point_labels, read_points, reference_levels, BenchPoint};

/// The opening marker's prefix and suffix, and the closing marker.
pub const BEGIN: &str = "<!-- table: ";
const BEGIN_END: &str = " -->";
/// The line that ends a generated table.
pub const END: &str = "<!-- /table -->";

/// Evaluation episodes behind the baselines' levels in `learn` tables (seeds 100…199).
const BASELINE_EPISODES: usize = 100;

/// A table marker that cannot be used.
fn marker_err(file: &str, line: usize, message: impl Into<String>) -> Error {
    Error::DocTable {
        location: format!("{file}:{line}"),
        message: message.into(),
    }
}

/// Every system parameter: name, default, unit and meaning (`PARAM_DOCS`).
fn params_markdown() -> String {
    let p = uav_isac_sim::SystemParams::default();
    let mut out =
        String::from("| name | default | unit | meaning (valid range) |\n|---|---|---|---|\n");
    for (name, unit, doc) in uav_isac_sim::params::PARAM_DOCS {
        let v = p
            .value(name)
            .map_or("–".into(), |v| uav_isac_sim::yaml::to_inline(&v));
        out.push_str(&format!("| `{name}` | `{v}` | {unit} | {doc} |\n"));
    }
    out
}

/// Every scheme's settings: scheme, key, default, unit and meaning (its descriptor's).
fn settings_markdown() -> String {
    let mut out = String::from(
        "| scheme | setting | default | unit | meaning (valid range) |\n|---|---|---|---|---|\n",
    );
    for s in crate::schemes::Scheme::all() {
        let Some(def) = s.settings() else { continue };
        let defaults = (def.defaults)();
        for (key, unit, doc) in def.docs.iter().flat_map(|d| d.iter()) {
            let v = defaults
                .get(*key)
                .map_or("–".into(), uav_isac_sim::yaml::to_inline);
            out.push_str(&format!("| `{s}` | `{key}` | `{v}` | {unit} | {doc} |\n"));
        }
    }
    out
}

/// A marker's text that names no table it can render.
fn spec_err(message: String) -> Error {
    Error::DocSpec { message }
}

/// The Markdown table that `spec` (the marker's text) names.
pub fn render(spec: &str, results: &Path) -> Result<String> {
    let words: Vec<&str> = spec.split_whitespace().collect();
    match words.as_slice() {
        ["aoi", sweep, param, rest @ ..] if rest.len() <= 1 => {
            let t = eval_table(results, sweep, rest.first())?;
            crate::figures::data::aoi_markdown(&t, param)
        }
        ["aoi-by", sweep, param, by, filter] => {
            let t = crate::results::table::Table::sweep_eval(results, sweep)
                .and_then(|t| t.filtered(filter))?;
            let by: Vec<&str> = by.split(',').collect();
            crate::figures::data::aoi_markdown_by(&t, param, &by)
        }
        ["gap", sweep, param] => {
            let t = crate::results::table::Table::sweep_eval(results, sweep)?;
            crate::figures::data::gap_markdown(&t, param, true)
        }
        ["sandwich", sweep, param] => {
            let t = crate::results::table::Table::sweep_eval(results, sweep)?;
            crate::figures::data::gap_markdown(&t, param, false)
        }
        ["observation"] => Ok(observation_markdown()),
        ["params"] => Ok(params_markdown()),
        ["settings"] => Ok(settings_markdown()),
        ["mismatch", sweep, k_users] => {
            let k: f64 = k_users
                .parse()
                .map_err(|_| spec_err(format!("`{k_users}` is not a number of users")))?;
            let t = crate::results::table::Table::sweep_eval(results, sweep)?;
            crate::figures::data::mismatch_markdown(&t, k)
        }
        ["keep-best", sweep, params] => {
            let t = crate::results::table::Table::sweep(
                results,
                crate::results::SweepTable::Curves,
                sweep,
            )?;
            let params: Vec<&str> = params.split(',').collect();
            crate::figures::data::keep_best_markdown(&t, &params)
        }
        ["best", sweep, params, rest @ ..] if rest.len() <= 1 => {
            let t = eval_table(results, sweep, rest.first())?;
            let params: Vec<&str> = params.split(',').collect();
            crate::figures::data::best_markdown(&t, &params)
        }
        ["holdout", sweep, params] => {
            let t = crate::results::table::Table::sweep(
                results,
                crate::results::SweepTable::Holdout,
                sweep,
            )?;
            let params: Vec<&str> = params.split(',').collect();
            crate::figures::data::holdout_markdown(&t, &params)
        }
        ["paired", sweep, param, a, b, rest @ ..] if rest.len() <= 1 => {
            let t = eval_table(results, sweep, rest.first())?;
            crate::figures::data::paired_markdown(&t, param, a, b)
        }
        ["paired-by", sweep, param, col, a, b, rest @ ..] if rest.len() <= 1 => {
            let t = eval_table(results, sweep, rest.first())?;
            crate::figures::data::paired_by_markdown(&t, param, col, a, b)
        }
        ["seeds", sweep, param, value] => {
            let value: f64 = value
                .parse()
                .map_err(|_| spec_err(format!("`{value}` is not a number ({param}'s value)")))?;
            let t = crate::results::table::Table::sweep_eval(results, sweep)?;
            crate::figures::data::seeds_markdown(&t, param, value)
        }
        ["learn", budgets, files @ ..] if !files.is_empty() => learn_table(budgets, files, results),
        _ => Err(spec_err(format!(
            "unknown table `{spec}`: valid forms are `aoi SWEEP PARAM [NAME=VALUE,...]`, \
             `aoi-by SWEEP PARAM COL,... NAME=VALUE,...`, \
             `seeds SWEEP PARAM VALUE`, `paired SWEEP PARAM SCHEME_A SCHEME_B [NAME=VALUE,...]`, \
             `paired-by SWEEP PARAM COL A B [NAME=VALUE,...]`, \
             `gap SWEEP PARAM`, `sandwich SWEEP PARAM`, `best SWEEP PARAM,... [NAME=VALUE,...]`, \
             `keep-best SWEEP PARAM,...`, `holdout SWEEP PARAM,...`, \
             `mismatch SWEEP K`, `observation`, `params`, `settings` and \
             `learn BUDGETS FILE...`"
        ))),
    }
}

/// Sweep `sweep`'s evaluation table, with the rows of `filter` (`NAME=VALUE,...`) when given.
fn eval_table(
    results: &Path,
    sweep: &str,
    filter: Option<&&str>,
) -> Result<crate::results::table::Table> {
    let t = crate::results::table::Table::sweep_eval(results, sweep)?;
    match filter {
        Some(filter) => t.filtered(filter),
        None => Ok(t),
    }
}

/// The learning-budget table of the `bench learn` files `files` at the core-second `budgets`,
/// beside KF-RAND's and KF-GREEDY's levels at each point.
fn learn_table(budgets: &str, files: &[&str], results: &Path) -> Result<String> {
    let budgets_s: Vec<f64> = budgets
        .split(',')
        .map(|b| {
            b.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| *v > 0.0 && v.is_finite())
        })
        .collect::<Option<_>>()
        .ok_or_else(|| {
            spec_err(format!(
                "budgets `{budgets}`: comma-separated core-seconds > 0"
            ))
        })?;
    let mut points = Vec::new();
    for f in files {
        points.extend(read_points(&results.join(f))?);
    }
    let levels = point_labels(&points)
        .iter()
        .map(|label| {
            let bp = BenchPoint::parse(label)?;
            reference_levels(&bp.params, BASELINE_EPISODES)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(budget_table(&points, &budgets_s, &levels))
}

/// The observation's features as a Markdown table: name, entries, scaling, bounds.
fn observation_markdown() -> String {
    let mut out = String::from("| feature | entries | scaling | bounds |\n|---|---|---|---|\n");
    for f in uav_isac_sim::env::observation::FEATURES {
        let entries = if f.per_user {
            "K".to_string()
        } else {
            f.entries.to_string()
        };
        out.push_str(&format!(
            "| `{}` | {entries} | {} | {} |\n",
            f.name,
            f.doc,
            f.bound.describe()
        ));
    }
    out
}

/// The text with every generated table rewritten, and the 1-based lines of the markers whose
/// tables changed. `file` names the text in errors.
pub fn refresh(text: &str, file: &str, results: &Path) -> Result<(String, Vec<usize>)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::with_capacity(text.len());
    let mut changed = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        out.push_str(line);
        out.push('\n');
        let Some(spec) = line
            .strip_prefix(BEGIN)
            .and_then(|s| s.strip_suffix(BEGIN_END))
        else {
            i += 1;
            continue;
        };
        let end = (i + 1..lines.len())
            .find(|&j| lines[j] == END || lines[j].starts_with(BEGIN))
            .filter(|&j| lines[j] == END)
            .ok_or_else(|| marker_err(file, i + 1, format!("table marker without `{END}`")))?;
        let table = render(spec, results).map_err(|e| marker_err(file, i + 1, e.to_string()))?;
        let old: String = lines[i + 1..end].iter().map(|l| format!("{l}\n")).collect();
        if old != table {
            changed.push(i + 1);
        }
        out.push_str(&table);
        out.push_str(END);
        out.push('\n');
        i = end + 1;
    }
    if !text.ends_with('\n') {
        out.pop();
    }
    Ok((out, changed))
}

/// Rewrites the generated tables of `path` in place (atomically); returns the marker lines
/// whose tables changed. With `check`, writes nothing.
pub fn refresh_file(path: &Path, results: &Path, check: bool) -> Result<Vec<usize>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let (new, changed) = refresh(&text, &path.display().to_string(), results)?;
    if !check && !changed.is_empty() {
        uav_isac_sim::io::write_atomic(path, |f| {
            use std::io::Write;
            f.write_all(new.as_bytes()).map_err(|e| Error::io(path, e))
        })?;
    }
    Ok(changed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_without_markers_is_unchanged() {
        let t = "# A\n\nplain | table |\n";
        let (out, changed) = refresh(t, "x.md", Path::new("nowhere")).unwrap();
        assert_eq!(out, t);
        assert!(changed.is_empty());
    }

    #[test]
    fn a_marker_without_end_names_its_line() {
        let t = "a\n<!-- table: aoi s p -->\n| x |\n";
        let e = refresh(t, "x.md", Path::new("nowhere"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("x.md:2:"), "{e}");
        assert!(e.contains("<!-- /table -->"), "{e}");
    }

    #[test]
    fn an_unknown_table_kind_names_the_valid_forms() {
        let t = "<!-- table: pie chart -->\n<!-- /table -->\n";
        let e = refresh(t, "x.md", Path::new("nowhere"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("x.md:1:") && e.contains("aoi SWEEP PARAM"),
            "{e}"
        );
    }
}
