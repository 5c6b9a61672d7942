//! The aggregates the figures and the generated docs show: means with confidence intervals by
//! scheme and parameter, smoothing, and Markdown tables.

use std::collections::BTreeMap;

use crate::error::Result;
use crate::results::table::Table;
use uav_isac_sim::stats::{ci95_half_width, mean};

/// The base parameters of the sweep that wrote `t` (its `sweep_spec` metadata): values derived
/// for a figure come from the sweep's own parameters, not the defaults.
pub fn sweep_base_params(t: &Table) -> Result<uav_isac_sim::SystemParams> {
    let spec = t
        .metadata(crate::results::meta::SWEEP_SPEC)?
        .ok_or_else(|| t.err("no `sweep_spec` metadata (not a sweep table)"))?;
    let origin = format!("{} (sweep_spec)", t.path.display());
    let file: crate::sweep::SweepFile = uav_isac_sim::yaml::parse(&spec, &origin)?;
    file.base_params(&origin)
}

/// Per scheme, sorted by x: (x, mean of y, 95 % CI half-width of y).
pub type SchemeSeries = BTreeMap<String, Vec<(f64, f64, f64)>>;

/// Groups y by (scheme, x) and returns means with 95 % confidence half-widths.
///
/// With `train_seeds` and more than one training seed in a group, the interval is across the
/// seeds' means (the training run is the unit of replication: pooling every episode of every
/// seed would hide the seed-to-seed spread); otherwise it is across episodes.
pub fn mean_ci_by_scheme(
    schemes: &[String],
    x: &[f64],
    y: &[f64],
    train_seeds: Option<&[f64]>,
) -> SchemeSeries {
    let mut groups: BTreeMap<(String, u64), BTreeMap<u64, Vec<f64>>> = BTreeMap::new();
    for (i, ((s, &xv), &yv)) in schemes.iter().zip(x).zip(y).enumerate() {
        let seed = train_seeds.map_or(0, |t| t[i].to_bits());
        groups
            .entry((s.clone(), xv.to_bits()))
            .or_default()
            .entry(seed)
            .or_default()
            .push(yv);
    }
    let mut out: SchemeSeries = BTreeMap::new();
    for ((s, xb), by_seed) in groups {
        let (m, ci) = if by_seed.len() > 1 {
            let seed_means: Vec<f64> = by_seed.values().map(|ys| mean(ys)).collect();
            (mean(&seed_means), ci95_half_width(&seed_means))
        } else {
            let ys: Vec<f64> = by_seed.into_values().flatten().collect();
            (mean(&ys), ci95_half_width(&ys))
        };
        out.entry(s).or_default().push((f64::from_bits(xb), m, ci));
    }
    for v in out.values_mut() {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out
}

/// Moving average with a centred window of `w` points (shrinking at the ends).
pub fn smooth(y: &[f64], w: usize) -> Vec<f64> {
    let h = w / 2;
    (0..y.len())
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(h), (i + h + 1).min(y.len()));
            mean(&y[lo..hi])
        })
        .collect()
}

/// Mean AoI ± 95 % CI per scheme and value of `param` (see [`mean_ci_by_scheme`]; training
/// seeds from the `train_seed` column when the table has one).
pub fn aoi_by_scheme(t: &Table, param: &str) -> Result<SchemeSeries> {
    let seeds =
        t.df.column("train_seed")
            .is_ok()
            .then(|| t.f64s("train_seed"))
            .transpose()?;
    Ok(mean_ci_by_scheme(
        &t.schemes()?,
        &t.f64s(param)?,
        &t.f64s("mean_aoi")?,
        seeds.as_deref(),
    ))
}

/// A Markdown table of mean AoI ± 95 % CI: one row per scheme (by its label), one column per
/// value of `param`.
pub fn aoi_markdown(t: &Table, param: &str) -> Result<String> {
    let data = aoi_by_scheme(t, param)?;
    let rows: Vec<(String, String)> = t
        .shown()?
        .into_iter()
        .filter(|s| data.contains_key(s.name()))
        .map(|s| (s.name().to_string(), s.label().to_string()))
        .collect();
    Ok(series_markdown(&data, param, "scheme", &rows))
}

/// Like [`aoi_markdown`], with one row per combination of the values of the `by` columns
/// (e.g. the readings of a baseline) instead of per scheme, in sorted order.
pub fn aoi_markdown_by(t: &Table, param: &str, by: &[&str]) -> Result<String> {
    let cols: Vec<Vec<String>> = by
        .iter()
        .map(|c| match t.f64s(c) {
            Ok(v) => Ok(v.iter().map(|x| x.to_string()).collect()),
            Err(_) => t.strs(c),
        })
        .collect::<Result<_>>()?;
    let labels: Vec<String> = (0..t.height())
        .map(|i| {
            by.iter()
                .zip(&cols)
                .map(|(c, v)| format!("{c} = {}", v[i]))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect();
    let data = mean_ci_by_scheme(&labels, &t.f64s(param)?, &t.f64s("mean_aoi")?, None);
    let rows: Vec<(String, String)> = data.keys().map(|k| (k.clone(), k.clone())).collect();
    Ok(series_markdown(&data, param, "reading", &rows))
}

/// A Markdown table of paired differences: per value of `param`, the mean over evaluation
/// episodes of scheme `a`'s AoI minus scheme `b`'s on the same episode (same evaluation seed;
/// each training seed of `a` paired with `b`), ± the 95 % interval of that mean. Both schemes
/// see the same layouts and target paths, so this interval is far narrower than the two
/// schemes' own intervals, which include the spread between episodes.
pub fn paired_markdown(t: &Table, param: &str, a: &str, b: &str) -> Result<String> {
    let points = point_labels(t, &[param])?;
    let diffs = paired_differences(t, &points, a, b)?;
    if diffs.is_empty() {
        return Err(t.err(format!("no rows of scheme {a}")));
    }
    let shown = t.shown()?;
    let label = |s: &str| -> Result<&str> {
        shown
            .iter()
            .find(|x| x.name() == s)
            .map(|x| x.label())
            .ok_or_else(|| t.err(format!("unknown scheme `{s}`")))
    };
    let head = format!("{} − {}", label(a)?, label(b)?);
    Ok(paired_rows_markdown(param, &head, diffs))
}

/// `| param | head (mean ± 95 % CI) | over |` with a row per point, in the points' order.
fn paired_rows_markdown(param: &str, head: &str, diffs: BTreeMap<&[String], RunDiffs>) -> String {
    let mut out = format!("| {param} | {head} (mean ± 95 % CI) | over |\n|---|---|---|\n");
    let mut rows: Vec<_> = diffs.into_iter().collect();
    rows.sort_by(|(p, _), (q, _)| point_order(p, q));
    for (xb, runs) in &rows {
        let (m, ci, over) = paired_summary(runs);
        out.push_str(&format!("| {} | {m:+.3} ± {ci:.3} | {over} |\n", xb[0]));
    }
    out
}

/// The AoI at `col` = `a` minus at `col` = `b` (a scheme's setting, say) on the same
/// evaluation episodes of the same scheme and training seed, per value of `param`, with its
/// 95 % interval (`| param | col = a − col = b | over |`).
pub fn paired_by_markdown(t: &Table, param: &str, col: &str, a: &str, b: &str) -> Result<String> {
    let points = point_labels(t, &[param])?;
    let (values, schemes) = (t.labels(col)?, t.schemes()?);
    let (seed, train, y) = (t.f64s("seed")?, t.f64s("train_seed")?, t.f64s("mean_aoi")?);
    let key = |i: usize| {
        (
            points[i].clone(),
            schemes[i].clone(),
            seed[i].to_bits(),
            train[i].to_bits(),
        )
    };
    let at_b: BTreeMap<_, f64> = (0..t.height())
        .filter(|&i| values[i] == b)
        .map(|i| (key(i), y[i]))
        .collect();
    let mut diffs: BTreeMap<&[String], RunDiffs> = BTreeMap::new();
    for i in (0..t.height()).filter(|&i| values[i] == a) {
        if let Some(yb) = at_b.get(&key(i)) {
            diffs
                .entry(points[i].as_slice())
                .or_default()
                .entry(train[i].to_bits())
                .or_default()
                .push(y[i] - yb);
        }
    }
    if diffs.is_empty() {
        return Err(t.err(format!("no episodes at both {col} = {a} and {col} = {b}")));
    }
    let head = format!("{col} = {a} − {col} = {b}");
    Ok(paired_rows_markdown(param, &head, diffs))
}

/// Per training run (its seed's bits): the per-episode paired differences.
type RunDiffs = BTreeMap<u64, Vec<f64>>;

/// Per point (`points`, one per row of `t`) and training run of scheme `a`: its per-episode
/// differences a − b, each of a's episodes paired with b's only run (a baseline) or with b's
/// run of the same training seed.
fn paired_differences<'p>(
    t: &Table,
    points: &'p [Vec<String>],
    a: &str,
    b: &str,
) -> Result<BTreeMap<&'p [String], RunDiffs>> {
    let (schemes, y) = (t.schemes()?, t.f64s("mean_aoi")?);
    let (seed, train) = (t.f64s("seed")?, t.f64s("train_seed")?);
    // (point, eval seed) → b's AoI per b's training run.
    let mut base: BTreeMap<(&[String], u64), BTreeMap<u64, f64>> = BTreeMap::new();
    for i in (0..y.len()).filter(|&i| schemes[i] == b) {
        base.entry((&points[i][..], seed[i] as u64))
            .or_default()
            .insert(train[i].to_bits(), y[i]);
    }
    let mut diffs: BTreeMap<&[String], RunDiffs> = BTreeMap::new();
    for i in (0..y.len()).filter(|&i| schemes[i] == a) {
        let yb = base
            .get(&(&points[i][..], seed[i] as u64))
            .and_then(|runs| match runs.len() {
                1 => runs.values().next(),
                _ => runs.get(&train[i].to_bits()),
            });
        let Some(yb) = yb else {
            return Err(t.err(format!(
                "{a}'s episode {} (training seed {}) at {} has no {b} episode",
                seed[i],
                train[i],
                points[i].join(", ")
            )));
        };
        diffs
            .entry(&points[i][..])
            .or_default()
            .entry(train[i].to_bits())
            .or_default()
            .push(y[i] - yb);
    }
    Ok(diffs)
}

/// Mean ± 95 % half-width of paired differences, and over what. One run: over its paired
/// episodes. Several: the training run is the unit of replication, so each run's mean
/// difference is one sample.
fn paired_summary(runs: &RunDiffs) -> (f64, f64, String) {
    match runs.values().collect::<Vec<_>>().as_slice() {
        [d] => (
            mean(d),
            ci95_half_width(d),
            format!("{} paired episodes", d.len()),
        ),
        all => {
            let per_run: Vec<f64> = all.iter().map(|d| mean(d)).collect();
            let n: Vec<usize> = all.iter().map(|d| d.len()).collect();
            let each = if n.iter().all(|k| *k == n[0]) {
                format!("{}", n[0])
            } else {
                format!("{}–{}", n.iter().min().unwrap(), n.iter().max().unwrap())
            };
            let over = format!("{} training runs, {each} paired episodes each", all.len());
            (mean(&per_run), ci95_half_width(&per_run), over)
        }
    }
}

/// Which wins at each point (the columns `params`): the learned scheme and the baseline (not
/// the bound) with the lowest mean AoI there — a learned scheme's mean over its runs' means —
/// and the paired difference of the two ± its 95 % interval, as [`paired_markdown`] pairs them.
/// The verdict is `learned` when the interval lies below 0, `baseline` when above, else
/// `level`. Both are picked on the same episodes they are compared on, which flatters each a
/// little; the paired tables of named schemes do not pick.
pub fn best_markdown(t: &Table, params: &[&str]) -> Result<String> {
    let (schemes, y, train) = (t.schemes()?, t.f64s("mean_aoi")?, t.f64s("train_seed")?);
    let points = point_labels(t, params)?;
    let shown = t.shown()?;
    // point → scheme → training run → AoI per episode.
    type Runs = BTreeMap<u64, Vec<f64>>;
    let mut cells: BTreeMap<&[String], BTreeMap<&str, Runs>> = BTreeMap::new();
    for i in 0..y.len() {
        cells
            .entry(&points[i][..])
            .or_default()
            .entry(schemes[i].as_str())
            .or_default()
            .entry(train[i].to_bits())
            .or_default()
            .push(y[i]);
    }
    let score = |runs: &Runs| mean(&runs.values().map(|v| mean(v)).collect::<Vec<_>>());
    let best = |at: &BTreeMap<&str, Runs>, learned: bool| {
        shown
            .iter()
            .filter(|s| !s.is_bound() && s.is_learned() == learned)
            .filter_map(|s| at.get(s.name()).map(|r| (s, score(r))))
            .fold(
                None,
                |b: Option<(&crate::schemes::Shown, f64)>, c| match b {
                    Some(b) if b.1 <= c.1 => Some(b),
                    _ => Some(c),
                },
            )
    };
    let mut out = format!(
        "| {} | best learned | best baseline | learned − baseline (mean ± 95 % CI) | over | verdict |\n|{}---|---|---|---|---|\n",
        params.join(" | "),
        "---|".repeat(params.len())
    );
    let mut rows: Vec<_> = cells.iter().collect();
    rows.sort_by(|(p, _), (q, _)| point_order(p, q));
    for (point, at) in rows {
        let cell = |s: Option<(&crate::schemes::Shown, f64)>| {
            s.map_or("—".to_string(), |(s, m)| {
                format!("{} ({m:.2})", s.label())
            })
        };
        let (l, b) = (best(at, true), best(at, false));
        let (diff, over, verdict) = match (l, b) {
            (Some((l, _)), Some((b, _))) => {
                let diffs = paired_differences(t, &points, l.name(), b.name())?;
                let runs = diffs
                    .get(point)
                    .ok_or_else(|| t.err(format!("no paired episodes at {}", point.join(", "))))?;
                let (m, ci, over) = paired_summary(runs);
                let verdict = if m + ci < 0.0 {
                    "learned"
                } else if m - ci > 0.0 {
                    "baseline"
                } else {
                    "level"
                };
                (format!("{m:+.3} ± {ci:.3}"), over, verdict.to_string())
            }
            _ => ("—".into(), "—".into(), "—".into()),
        };
        out.push_str(&format!(
            "| {} | {} | {} | {diff} | {over} | {verdict} |\n",
            point.join(" | "),
            cell(l),
            cell(b)
        ));
    }
    Ok(out)
}

/// Each row's values of the `params` columns as text (numbers as Rust prints them, text and
/// `null` as written), the key of a table row per grid point.
fn point_labels(t: &Table, params: &[&str]) -> Result<Vec<Vec<String>>> {
    let cols: Vec<Vec<String>> = params.iter().map(|c| t.labels(c)).collect::<Result<_>>()?;
    Ok((0..t.height())
        .map(|i| cols.iter().map(|c| c[i].clone()).collect())
        .collect())
}

/// Grid points in numeric order of their values (`null` and other words after numbers).
fn point_order(a: &[String], b: &[String]) -> std::cmp::Ordering {
    let key = |v: &String| v.parse::<f64>().map_err(|_| v.clone());
    a.iter()
        .zip(b)
        .map(|(x, y)| match (key(x), key(y)) {
            (Ok(x), Ok(y)) => x.total_cmp(&y),
            (Ok(_), Err(_)) => std::cmp::Ordering::Less,
            (Err(_), Ok(_)) => std::cmp::Ordering::Greater,
            (Err(x), Err(y)) => x.cmp(&y),
        })
        .find(|o| o.is_ne())
        .unwrap_or(std::cmp::Ordering::Equal)
}

/// Each scheme's gap to the lower bound per value of `param`: AoI − bound on the same episode,
/// averaged (for a learned scheme with several training seeds, each seed's mean gap first,
/// and the interval across seeds; otherwise across episodes), ± its 95 % interval.
pub fn gaps_by_scheme(t: &Table, param: &str) -> Result<SchemeSeries> {
    let bound = crate::schemes::bound::SCHEME.name;
    let x = t.f64s(param)?;
    let reference: BTreeMap<u64, String> = x.iter().map(|v| (v.to_bits(), bound.into())).collect();
    if !t.schemes()?.iter().any(|s| s == bound) {
        return Err(t.err("no rows of the lower bound (scheme `bound`)"));
    }
    gaps_to(t, param, &reference)
}

/// The best known policy at each value of `param`: the scheme (not the bound) of least mean
/// AoI over the table's episodes (a learner's mean over its training seeds), the upper side
/// of the sandwich [bound, best known] in which the optimum lies. Ties go to the earlier
/// scheme in legend order.
pub fn best_known(t: &Table, param: &str) -> Result<BTreeMap<u64, String>> {
    let aoi = aoi_by_scheme(t, param)?;
    let mut best: BTreeMap<u64, (f64, String)> = BTreeMap::new();
    for s in t.shown()? {
        if s.is_bound() {
            continue;
        }
        for &(x, mean, _) in aoi.get(s.name()).into_iter().flatten() {
            let slot = best
                .entry(x.to_bits())
                .or_insert((f64::INFINITY, String::new()));
            if mean < slot.0 {
                *slot = (mean, s.name().to_string());
            }
        }
    }
    Ok(best.into_iter().map(|(x, (_, s))| (x, s)).collect())
}

/// Each scheme's AoI less `reference`'s on the same episode, per value of `param`
/// (`reference` maps a value's bits to a scheme; a learned reference counts as the mean over
/// its training seeds on each episode). Averaged and with intervals as [`gaps_by_scheme`].
pub fn gaps_to(t: &Table, param: &str, reference: &BTreeMap<u64, String>) -> Result<SchemeSeries> {
    let (schemes, x, y, seed) = (
        t.schemes()?,
        t.f64s(param)?,
        t.f64s("mean_aoi")?,
        t.f64s("seed")?,
    );
    let mut sums: BTreeMap<(u64, u64), (f64, usize)> = BTreeMap::new();
    for i in 0..y.len() {
        if reference.get(&x[i].to_bits()) == Some(&schemes[i]) {
            let e = sums.entry((x[i].to_bits(), seed[i] as u64)).or_default();
            e.0 += y[i];
            e.1 += 1;
        }
    }
    let floor: BTreeMap<(u64, u64), f64> = sums
        .into_iter()
        .map(|(k, (s, n))| (k, s / n as f64))
        .collect();
    let (mut names, mut xs, mut gaps, mut train) = (vec![], vec![], vec![], vec![]);
    let train_seed =
        t.df.column("train_seed")
            .is_ok()
            .then(|| t.f64s("train_seed"))
            .transpose()?;
    let bound = crate::schemes::bound::SCHEME.name;
    for i in (0..y.len()).filter(|&i| schemes[i] != bound) {
        let Some(b) = floor.get(&(x[i].to_bits(), seed[i] as u64)) else {
            let against = reference.get(&x[i].to_bits()).map_or("–", |s| s.as_str());
            return Err(t.err(format!(
                "{}'s episode {} at {param} = {} has no row of {against}",
                schemes[i], seed[i], x[i]
            )));
        };
        names.push(schemes[i].clone());
        xs.push(x[i]);
        gaps.push(y[i] - b);
        train.push(train_seed.as_ref().map_or(0.0, |s| s[i]));
    }
    Ok(mean_ci_by_scheme(
        &names,
        &xs,
        &gaps,
        train_seed.as_ref().map(|_| &train[..]),
    ))
}

/// A Markdown table of the sandwich and every scheme's place in it: one column per value of
/// `param`; a row of the lower bound, of the best known policy ([`best_known`]) and of the
/// sandwich's width (best known − bound on the same episodes ± its 95 % interval: what is still
/// unknown about the optimum); then per scheme its gap to the bound ± its interval ([`gaps_by_scheme`]), in
/// parentheses the gap's share of its distance to the floor 1, (AoI − bound)/(AoI − 1), and
/// after `·` its excess over the best known policy on the same episodes ± its interval.
/// Without `schemes`, the sandwich's three rows alone.
pub fn gap_markdown(t: &Table, param: &str, schemes: bool) -> Result<String> {
    let gaps = gaps_by_scheme(t, param)?;
    let best = best_known(t, param)?;
    let over_best = gaps_to(t, param, &best)?;
    let aoi = aoi_by_scheme(t, param)?;
    let (xs, mut out) = table_head(&aoi, param, "scheme");
    let at = |v: &[(f64, f64, f64)], x: f64| v.iter().find(|p| p.0 == x).copied();
    let floor = aoi
        .get(crate::schemes::bound::SCHEME.name)
        .cloned()
        .unwrap_or_default();
    let shown = t.shown()?;
    let row = |head: &str, cell: &dyn Fn(f64) -> Option<String>| -> String {
        let cells: Vec<String> = xs.iter().map(|&x| cell(x).unwrap_or("–".into())).collect();
        format!("| {head} | {} |\n", cells.join(" | "))
    };
    out.push_str(&row("lower bound (AoI)", &|x| {
        at(&floor, x).map(|p| format!("{:.3}", p.1))
    }));
    let best_at = |x: f64| best.get(&x.to_bits());
    out.push_str(&row("best known policy (AoI)", &|x| {
        let name = best_at(x)?;
        let a = at(&aoi[name.as_str()], x)?;
        Some(format!("{:.3} ({name})", a.1))
    }));
    out.push_str(&row("sandwich width", &|x| {
        let g = at(gaps.get(best_at(x)?.as_str())?, x)?;
        Some(format!("{:.3} ± {:.3}", g.1, g.2))
    }));
    for s in shown
        .iter()
        .filter(|s| schemes && gaps.contains_key(s.name()))
    {
        out.push_str(&row(s.label(), &|x| {
            let g = at(&gaps[s.name()], x)?;
            let share = match at(&aoi[s.name()], x) {
                Some(a) if a.1 > 1.0 => format!(" ({:.0} %)", 100.0 * g.1 / (a.1 - 1.0)),
                _ => String::new(),
            };
            let excess = match at(&over_best[s.name()], x) {
                _ if best_at(x).map(|b| b.as_str()) == Some(s.name()) => " · best".to_string(),
                Some(e) => format!(" · {:+.3} ± {:.3}", e.1, e.2),
                None => String::new(),
            };
            Some(format!("{:+.3} ± {:.3}{share}{excess}", g.1, g.2))
        }));
    }
    Ok(out)
}

/// The sorted values of `param` in `data`, and a Markdown table's head with a column per value.
fn table_head(data: &SchemeSeries, param: &str, head: &str) -> (Vec<f64>, String) {
    let mut xs: Vec<f64> = data.values().flatten().map(|p| p.0).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let out = format!(
        "| {head} | {} |\n|---|{}\n",
        xs.iter()
            .map(|x| format!("{param} = {x}"))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(xs.len())
    );
    (xs, out)
}

/// The Markdown of `data`: a column per value of `param`, a row per (key, label) of `rows`.
fn series_markdown(
    data: &SchemeSeries,
    param: &str,
    head: &str,
    rows: &[(String, String)],
) -> String {
    let (xs, mut out) = table_head(data, param, head);
    for (key, label) in rows {
        let cells: Vec<String> = xs
            .iter()
            .map(|x| match data[key].iter().find(|p| p.0 == *x) {
                Some(p) => format!("{:.2} ± {:.2}", p.1, p.2),
                None => "–".into(),
            })
            .collect();
        out.push_str(&format!("| {label} | {} |\n", cells.join(" | ")));
    }
    out
}

/// A Markdown table of a training-seed replication at the point where `param` = `value`: per
/// scheme (by its label), the mean AoI ± 95 % CI (across the training seeds' means for a
/// scheme with several seeds, across episodes otherwise) and each seed's mean.
pub fn seeds_markdown(t: &Table, param: &str, value: f64) -> Result<String> {
    let schemes = t.schemes()?;
    let x = t.f64s(param)?;
    let y = t.f64s("mean_aoi")?;
    let seeds = t.f64s("train_seed")?;
    if !x.contains(&value) {
        return Err(t.err(format!("no rows with {param} = {value}")));
    }
    let mut by_scheme: BTreeMap<&str, BTreeMap<u64, Vec<f64>>> = BTreeMap::new();
    for i in (0..y.len()).filter(|&i| x[i] == value) {
        by_scheme
            .entry(schemes[i].as_str())
            .or_default()
            .entry(seeds[i] as u64)
            .or_default()
            .push(y[i]);
    }
    let mut out = String::from("| scheme | mean AoI | per training seed |\n|---|---|---|\n");
    for scheme in t.shown()? {
        let Some(runs) = by_scheme.get(scheme.name()) else {
            continue;
        };
        let means: Vec<f64> = runs.values().map(|v| mean(v)).collect();
        let (m, ci, per_seed) = if means.len() > 1 {
            let list: Vec<String> = runs
                .iter()
                .zip(&means)
                .map(|((s, _), m)| format!("{s}: {m:.2}"))
                .collect();
            (mean(&means), ci95_half_width(&means), list.join(", "))
        } else {
            let ys: Vec<f64> = runs.values().flatten().copied().collect();
            (mean(&ys), ci95_half_width(&ys), "–".to_string())
        };
        out.push_str(&format!(
            "| {} | {m:.2} ± {ci:.2} | {per_seed} |\n",
            scheme.label()
        ));
    }
    Ok(out)
}

/// What keep-best changed, from a sweep's training curves (`t`): per learned scheme and point
/// (the columns `params`), the validation AoI of each run's final policy and of the policy
/// keep-best returned (the best validation point, the earliest on ties, as the driver keeps
/// it), their difference ± its 95 % interval over runs, and how many runs returned their first
/// validated policy — for R-SAC, whose actor has not moved by then, the untrained planner.
pub fn keep_best_markdown(t: &Table, params: &[&str]) -> Result<String> {
    let (schemes, jobs) = (t.schemes()?, t.strs("job_id")?);
    let (points, episode) = (point_labels(t, params)?, t.f64s("episode")?);
    let val = t.f64s(crate::results::columns::curve::EVAL_MEAN_AOI)?;
    // Per run: its scheme, point and validation points (episode, AoI).
    type Run<'a> = (&'a str, &'a [String], Vec<(f64, f64)>);
    let mut runs: BTreeMap<&str, Run> = BTreeMap::new();
    for i in (0..val.len()).filter(|&i| val[i].is_finite()) {
        runs.entry(jobs[i].as_str())
            .or_insert((schemes[i].as_str(), &points[i], Vec::new()))
            .2
            .push((episode[i], val[i]));
    }
    if runs.is_empty() {
        return Err(t.err("no validation points (eval_mean_aoi) in any run"));
    }
    // (scheme, point) → per run (final, keep-best, kept its first).
    type Outcomes = Vec<(f64, f64, bool)>;
    let mut cells: BTreeMap<(&str, &[String]), Outcomes> = BTreeMap::new();
    for (scheme, point, mut vals) in runs.into_values() {
        vals.sort_by(|a, b| a.0.total_cmp(&b.0));
        let best = vals
            .iter()
            .enumerate()
            .fold(0, |b, (i, p)| if p.1 < vals[b].1 { i } else { b });
        let last = vals[vals.len() - 1].1;
        cells
            .entry((scheme, point))
            .or_default()
            .push((last, vals[best].1, best == 0));
    }
    let mut out = format!(
        "| scheme | {} | runs | validation AoI, final policy | validation AoI, keep-best policy | final − keep-best | runs that kept their first validated policy |\n|---|{}---|---|---|---|---|\n",
        params.join(" | "),
        "---|".repeat(params.len())
    );
    for s in t.shown()? {
        let mut rows: Vec<_> = cells.iter().filter(|((n, _), _)| *n == s.name()).collect();
        rows.sort_by(|((_, a), _), ((_, b), _)| point_order(a, b));
        for ((_, point), v) in rows {
            let finals: Vec<f64> = v.iter().map(|r| r.0).collect();
            let bests: Vec<f64> = v.iter().map(|r| r.1).collect();
            let diffs: Vec<f64> = v.iter().map(|r| r.0 - r.1).collect();
            let spread = if v.len() > 1 {
                format!(" ± {:.3}", ci95_half_width(&diffs))
            } else {
                String::new()
            };
            out.push_str(&format!(
                "| {} | {} | {} | {:.3} | {:.3} | {:+.3}{spread} | {} of {} |\n",
                s.label(),
                point.join(" | "),
                v.len(),
                mean(&finals),
                mean(&bests),
                mean(&diffs),
                v.iter().filter(|r| r.2).count(),
                v.len()
            ));
        }
    }
    Ok(out)
}

/// A held-out judgement's runs: run seed → episode → [returned, final] AoI.
type HoldoutRuns = BTreeMap<u64, BTreeMap<u64, [f64; 2]>>;
/// The baselines judged at a point: baseline → episode → AoI.
type HoldoutRefs = BTreeMap<String, BTreeMap<u64, f64>>;

/// A holdout table's trainings by (scheme, point) and its baselines by point.
type HoldoutCells = (
    BTreeMap<(String, Vec<String>), HoldoutRuns>,
    BTreeMap<Vec<String>, HoldoutRefs>,
);

/// A holdout table's rows by (scheme, point) and its baselines' by point.
fn holdout_cells(t: &Table, params: &[&str]) -> Result<HoldoutCells> {
    use crate::results::columns::holdout::{BASELINE, POLICY};
    let (schemes, seeds, policy) = (t.schemes()?, t.f64s("train_seed")?, t.strs(POLICY)?);
    let (episode, aoi) = (t.f64s("seed")?, t.f64s("mean_aoi")?);
    let points = point_labels(t, params)?;
    let mut cells: BTreeMap<(String, Vec<String>), HoldoutRuns> = BTreeMap::new();
    let mut refs: BTreeMap<Vec<String>, HoldoutRefs> = BTreeMap::new();
    for i in 0..t.height() {
        let slot = match policy[i].as_str() {
            "returned" => 0,
            "final" => 1,
            BASELINE => {
                refs.entry(points[i].clone())
                    .or_default()
                    .entry(schemes[i].clone())
                    .or_default()
                    .insert(episode[i].to_bits(), aoi[i]);
                continue;
            }
            other => return Err(t.err(format!("unknown {POLICY} `{other}`"))),
        };
        cells
            .entry((schemes[i].clone(), points[i].clone()))
            .or_default()
            .entry(seeds[i].to_bits())
            .or_default()
            .entry(episode[i].to_bits())
            .or_insert([f64::NAN; 2])[slot] = aoi[i];
    }
    Ok((cells, refs))
}

/// Each training's returned (keep-best's) and final policy on the held-out validation
/// episodes, from a sweep's holdout table (`t`): per learned scheme and point (the columns
/// `params`), the mean AoI of each policy, the paired difference final − returned (per
/// episode, then per run) ± its 95 % interval — over runs when there are several, else over
/// the run's episodes — and how many runs' final policy did better. Where baselines were
/// judged on the same episodes (`policy` = `baseline`), each policy's paired difference to the
/// best of them at that point (the lowest mean on these episodes, which favours the baseline).
pub fn holdout_markdown(t: &Table, params: &[&str]) -> Result<String> {
    let (cells, refs) = holdout_cells(t, params)?;
    if cells.is_empty() {
        return Err(t.err("no held-out judgements of a training"));
    }
    let shown = t.shown()?;
    let label_of = |name: &str| {
        shown
            .iter()
            .find(|s| s.name() == name)
            .map_or(name.to_string(), |s| s.label().to_string())
    };
    let mut out = format!(
        "| scheme | {} | runs | held-out AoI, returned policy | held-out AoI, final policy | final − returned | runs whose final policy did better | best baseline | returned − best baseline | final − best baseline |\n|---|{}---|---|---|---|---|---|---|---|\n",
        params.join(" | "),
        "---|".repeat(params.len())
    );
    for s in &shown {
        let mut rows: Vec<_> = cells.iter().filter(|((n, _), _)| n == s.name()).collect();
        rows.sort_by(|((_, a), _), ((_, b), _)| point_order(a, b));
        for ((_, point), runs) in rows {
            // Per run: its mean returned AoI and, where the run kept its final policy, the
            // final one's mean and the per-episode differences. Runs recorded before final
            // policies were kept have returned rows only.
            let mut returned = Vec::new();
            let mut finals: Vec<(f64, Vec<f64>)> = Vec::new();
            for episodes in runs.values() {
                let col = |k: usize| episodes.values().map(|v| v[k]).collect::<Vec<f64>>();
                if episodes.values().any(|v| v[0].is_nan()) {
                    return Err(t.err("an episode with a final policy but no returned one"));
                }
                returned.push(mean(&col(0)));
                match episodes.values().filter(|v| v[1].is_nan()).count() {
                    0 => finals.push((
                        mean(&col(1)),
                        episodes.values().map(|v| v[1] - v[0]).collect(),
                    )),
                    n if n == episodes.len() => {}
                    _ => return Err(t.err("a run with a final policy on some episodes only")),
                }
            }
            let runs_cell = if finals.len() == returned.len() {
                returned.len().to_string()
            } else {
                format!("{} (final kept by {})", returned.len(), finals.len())
            };
            let none = "—".to_string();
            let (final_cell, diff_cell, better_cell) = if finals.is_empty() {
                ("not kept".to_string(), none.clone(), none.clone())
            } else {
                let run_diffs: Vec<f64> = finals.iter().map(|r| mean(&r.1)).collect();
                let better = run_diffs.iter().filter(|d| **d < 0.0).count();
                (
                    format!(
                        "{:.3}",
                        mean(&finals.iter().map(|r| r.0).collect::<Vec<_>>())
                    ),
                    paired_cell(&finals.iter().map(|r| r.1.clone()).collect::<Vec<_>>()),
                    format!("{better} of {}", finals.len()),
                )
            };
            let (best_cell, ret_ref, fin_ref) = match best_baseline(refs.get(point), runs) {
                Some((name, reference)) => {
                    // Per run, each policy's per-episode difference to the baseline.
                    let against = |k: usize| -> Vec<Vec<f64>> {
                        runs.values()
                            .filter(|e| e.values().all(|v| !v[k].is_nan()))
                            .map(|e| e.iter().map(|(ep, v)| v[k] - reference[ep]).collect())
                            .collect()
                    };
                    let finals = against(1);
                    let fin = if finals.is_empty() {
                        none.clone()
                    } else {
                        paired_cell(&finals)
                    };
                    let m = mean(&reference.values().copied().collect::<Vec<_>>());
                    (
                        format!("{} ({m:.3})", label_of(name)),
                        paired_cell(&against(0)),
                        fin,
                    )
                }
                None => (none.clone(), none.clone(), none),
            };
            out.push_str(&format!(
                "| {} | {} | {runs_cell} | {:.3} | {final_cell} | {diff_cell} | {better_cell} | {best_cell} | {ret_ref} | {fin_ref} |\n",
                s.label(),
                point.join(" | "),
                mean(&returned),
            ));
        }
    }
    Ok(out)
}

/// A paired difference's cell from each run's per-episode differences: the mean over runs of
/// their means ± its 95 % interval, across runs when there are several, else across the one
/// run's episodes.
fn paired_cell(runs: &[Vec<f64>]) -> String {
    let run_means: Vec<f64> = runs.iter().map(|d| mean(d)).collect();
    let ci = if runs.len() > 1 {
        ci95_half_width(&run_means)
    } else {
        ci95_half_width(&runs[0])
    };
    format!("{:+.3} ± {ci:.3}", mean(&run_means))
}

/// The baseline with the lowest mean AoI among those judged on every episode of every run of
/// `runs` (the first in name order on a tie), and its AoI per episode.
fn best_baseline<'a>(
    refs: Option<&'a BTreeMap<String, BTreeMap<u64, f64>>>,
    runs: &BTreeMap<u64, BTreeMap<u64, [f64; 2]>>,
) -> Option<(&'a str, &'a BTreeMap<u64, f64>)> {
    let covers =
        |r: &BTreeMap<u64, f64>| runs.values().all(|e| e.keys().all(|k| r.contains_key(k)));
    refs?
        .iter()
        .filter(|(_, r)| covers(r))
        .map(|(n, r)| {
            (
                n.as_str(),
                r,
                mean(&r.values().copied().collect::<Vec<_>>()),
            )
        })
        .fold(
            None,
            |best: Option<(&str, &BTreeMap<u64, f64>, f64)>, c| match best {
                Some(b) if b.2 <= c.2 => Some(b),
                _ => Some(c),
            },
        )
        .map(|(n, r, _)| (n, r))
}

/// The kinds of model uncertainty of the `mismatch` sweep: (column, axis title, the column's
/// value in the paper's model), in panel order (docs/MODEL.md, "Model uncertainty").
pub const MISMATCH_AXES: [(&str, &str, &str); 3] = [
    (
        "target_accel_std_mps2",
        "Target acceleration σ_a (m/s²)",
        "0",
    ),
    (
        "rician_k_db",
        "Rician K-factor (dB; LoS: line of sight)",
        "null",
    ),
    ("rcs_swerling", "RCS fluctuation (Swerling case)", "0"),
];

/// Per kind of uncertainty (in [`MISMATCH_AXES`] order) at `k_users` users: its levels from the
/// paper's model (first) to the most severe, each as (tick label, mean AoI ± 95 % CI per
/// scheme). A row belongs to a kind when that column departs from the paper and the others do
/// not; the paper's rows are every kind's first level. Severity grows with σ_a and the
/// Swerling case, and as the K-factor falls.
pub fn mismatch_levels(t: &Table, k_users: f64) -> Result<Vec<Vec<(String, SchemeSeries)>>> {
    let (schemes, k, y) = (t.schemes()?, t.f64s("k_users")?, t.f64s("mean_aoi")?);
    let seeds = t.f64s("train_seed")?;
    // Every column as text (rician_k_db is text: null among numbers).
    let cols: Vec<Vec<String>> = MISMATCH_AXES
        .iter()
        .map(|(c, _, _)| match t.f64s(c) {
            Ok(v) => Ok(v.iter().map(|x| format!("{x}")).collect()),
            Err(_) => t.strs(c),
        })
        .collect::<Result<_>>()?;
    let departs = |a: usize, i: usize| cols[a][i] != MISMATCH_AXES[a].2;
    let severity = |a: usize, v: &str| -> f64 {
        match (a, v.parse::<f64>()) {
            (_, Err(_)) => f64::NEG_INFINITY,
            (1, Ok(x)) => -x,
            (_, Ok(x)) => x,
        }
    };
    let mut out = Vec::new();
    for (a, col) in cols.iter().enumerate() {
        let rows: Vec<usize> = (0..t.height())
            .filter(|&i| k[i] == k_users)
            .filter(|&i| (0..MISMATCH_AXES.len()).all(|b| b == a || !departs(b, i)))
            .collect();
        let mut levels: Vec<String> = rows.iter().map(|&i| col[i].clone()).collect();
        levels.sort_by(|u, v| severity(a, u).total_cmp(&severity(a, v)));
        levels.dedup();
        let mut axis = Vec::new();
        for level in levels {
            let at: Vec<usize> = rows
                .iter()
                .copied()
                .filter(|&i| cols[a][i] == level)
                .collect();
            let pick = |v: &[f64]| at.iter().map(|&i| v[i]).collect::<Vec<f64>>();
            let names: Vec<String> = at.iter().map(|&i| schemes[i].clone()).collect();
            let data =
                mean_ci_by_scheme(&names, &vec![0.0; at.len()], &pick(&y), Some(&pick(&seeds)));
            let label = if level == "null" {
                "LoS".to_string()
            } else {
                level
            };
            axis.push((label, data));
        }
        out.push(axis);
    }
    Ok(out)
}

/// A Markdown table of the `mismatch` sweep at `k_users` users: one row per scheme, one column
/// per level of each kind of uncertainty (the paper's model first), mean AoI ± 95 % CI.
pub fn mismatch_markdown(t: &Table, k_users: f64) -> Result<String> {
    let axes = mismatch_levels(t, k_users)?;
    let mut head = vec!["paper".to_string()];
    let mut cells: Vec<Vec<&SchemeSeries>> = vec![];
    let paper = axes.iter().find_map(|a| a.first().map(|l| &l.1));
    cells.push(paper.into_iter().collect());
    let (prefix, unit) = (["σ_a = ", "κ = ", "Swerling "], [" m/s²", " dB", ""]);
    for (a, axis) in axes.iter().enumerate() {
        for (label, data) in axis.iter().skip(1) {
            head.push(format!("{}{label}{}", prefix[a], unit[a]));
            cells.push(vec![data]);
        }
    }
    let mut out = format!(
        "| scheme | {} |\n|---|{}\n",
        head.join(" | "),
        "---|".repeat(head.len())
    );
    for s in t.shown()? {
        let row: Vec<String> = cells
            .iter()
            .map(|c| {
                c.first()
                    .and_then(|d| d.get(s.name()))
                    .and_then(|v| v.first())
                    .map_or("–".into(), |p| format!("{:.2} ± {:.2}", p.1, p.2))
            })
            .collect();
        if row.iter().any(|c| c != "–") {
            out.push_str(&format!("| {} | {} |\n", s.label(), row.join(" | ")));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use polars::prelude::*;

    #[test]
    fn paired_differences_pair_episodes_by_seed() {
        // KF-GREEDY and R-SAC on the same three episodes; R-SAC 0.1 lower on each, though the
        // episodes differ by far more than that.
        let df = df!(
            "scheme" => ["kf-greedy", "kf-greedy", "kf-greedy", "rsac", "rsac", "rsac"],
            "seed" => [100i64, 101, 102, 102, 100, 101],
            "train_seed" => [-1i64, -1, -1, 0, 0, 0],
            "k_users" => [6.0, 6.0, 6.0, 6.0, 6.0, 6.0],
            "mean_aoi" => [1.0, 3.0, 5.0, 4.9, 0.9, 2.9],
        )
        .unwrap();
        let t = Table {
            df,
            path: "t.parquet".into(),
        };
        let md = paired_markdown(&t, "k_users", "rsac", "kf-greedy").unwrap();
        assert!(
            md.contains("| 6 | -0.100 ± 0.000 | 3 paired episodes |"),
            "{md}"
        );
        let e = paired_markdown(&t, "k_users", "sac", "kf-greedy").unwrap_err();
        assert!(e.to_string().contains("no rows of scheme sac"), "{e}");
    }

    #[test]
    fn paired_differences_of_several_training_runs_have_an_interval_across_runs() {
        // Two R-SAC runs on the same two episodes: run 0 is 0.1 below KF-GREEDY on each, run 1
        // 0.3 below. Pooling the four differences would give a narrow interval; across the
        // runs' means (−0.1, −0.3) it is t(1) · 0.1414 / √2 = 1.271.
        let df = df!(
            "scheme" => ["kf-greedy", "kf-greedy", "rsac", "rsac", "rsac", "rsac"],
            "seed" => [100i64, 101, 100, 101, 100, 101],
            "train_seed" => [-1i64, -1, 0, 0, 1, 1],
            "k_users" => [6.0, 6.0, 6.0, 6.0, 6.0, 6.0],
            "mean_aoi" => [1.0, 3.0, 0.9, 2.9, 0.7, 2.7],
        )
        .unwrap();
        let t = Table {
            df,
            path: "t.parquet".into(),
        };
        let md = paired_markdown(&t, "k_users", "rsac", "kf-greedy").unwrap();
        assert!(
            md.contains("| 6 | -0.200 ± 1.271 | 2 training runs, 2 paired episodes each |"),
            "{md}"
        );
        // Both learned, two runs each: run s of one is paired with run s of the other (not
        // every run with whichever of the other's runs came last).
        let df = df!(
            "scheme" => ["sac", "sac", "sac", "sac", "a2c", "a2c", "a2c", "a2c"],
            "seed" => [100i64, 101, 100, 101, 100, 101, 100, 101],
            "train_seed" => [0i64, 0, 1, 1, 0, 0, 1, 1],
            "k_users" => [6.0; 8],
            "mean_aoi" => [1.0, 2.0, 1.0, 2.0, 1.5, 2.5, 3.0, 4.0],
        )
        .unwrap();
        let t = Table {
            df,
            path: "t.parquet".into(),
        };
        let md = paired_markdown(&t, "k_users", "sac", "a2c").unwrap();
        // Runs' mean differences −0.5 and −2.0: mean −1.25, t(1) · 1.0607 / √2 = 9.530.
        assert!(md.contains("| 6 | -1.250 ± 9.530 |"), "{md}");
    }

    #[test]
    fn best_tables_pair_the_best_learned_scheme_with_the_best_baseline_and_say_who_wins() {
        // Two episodes per point. K = 6: SAC (the better learned scheme) 0.5 below KF-GREEDY
        // (the better baseline) on each; K = 9: baselines only; K = 12: SAC 1 above; K = 15:
        // A2C above on one episode, below on the other. The bound is lowest everywhere and is
        // never the baseline.
        let mut rows: Vec<(&str, i64, i64, f64, f64)> = Vec::new();
        for (k, scheme, run, aoi) in [
            (6.0, "kf-greedy", -1, [1.0, 3.0]),
            (6.0, "kf-lookahead", -1, [1.1, 3.1]),
            (6.0, "kf-rand", -1, [5.0, 5.0]),
            (6.0, "sac", 0, [0.5, 2.5]),
            (6.0, "a2c", 0, [2.0, 4.0]),
            (6.0, "bound", -1, [0.1, 0.1]),
            (9.0, "kf-greedy", -1, [1.0, 1.0]),
            (12.0, "kf-greedy", -1, [2.0, 2.0]),
            (12.0, "sac", 0, [3.0, 3.0]),
            (12.0, "bound", -1, [1.0, 1.0]),
            (15.0, "kf-greedy", -1, [1.0, 3.0]),
            (15.0, "a2c", 0, [1.5, 2.5]),
        ] {
            for (e, y) in aoi.into_iter().enumerate() {
                rows.push((scheme, 100 + e as i64, run, k, y));
            }
        }
        let df = df!(
            "scheme" => rows.iter().map(|r| r.0).collect::<Vec<_>>(),
            "seed" => rows.iter().map(|r| r.1).collect::<Vec<_>>(),
            "train_seed" => rows.iter().map(|r| r.2).collect::<Vec<_>>(),
            "k_users" => rows.iter().map(|r| r.3).collect::<Vec<_>>(),
            "mean_aoi" => rows.iter().map(|r| r.4).collect::<Vec<_>>(),
        )
        .unwrap();
        let t = Table {
            df,
            path: "t.parquet".into(),
        };
        let md = best_markdown(&t, &["k_users"]).unwrap();
        let lines: Vec<&str> = md.lines().skip(2).collect();
        assert_eq!(
            lines[..3],
            [
                "| 6 | SAC (proposed) (1.50) | KF-GREEDY (ours) (2.00) | -0.500 ± 0.000 | 2 paired episodes | learned |",
                "| 9 | — | KF-GREEDY (ours) (1.00) | — | — | — |",
                "| 12 | SAC (proposed) (3.00) | KF-GREEDY (ours) (2.00) | +1.000 ± 0.000 | 2 paired episodes | baseline |",
            ],
            "{md}"
        );
        assert!(
            lines[3].starts_with("| 15 | A2C (2.00) | KF-GREEDY (ours) (2.00) | +0.000 ± ")
                && lines[3].ends_with("| level |"),
            "{md}"
        );
    }

    #[test]
    fn the_gap_table_gives_the_sandwich_and_each_scheme_against_both_sides() {
        // Two episodes at K = 6. KF-LOOKAHEAD (mean 1.3) is the best known policy, below
        // KF-GREEDY (1.4) and SAC's two runs (means 1.2 and 1.6: 1.4 over runs).
        let mut rows: Vec<(&str, i64, i64, f64)> = Vec::new();
        for (scheme, run, aoi) in [
            ("bound", -1, [1.0, 1.0]),
            ("kf-greedy", -1, [1.2, 1.6]),
            ("kf-lookahead", -1, [1.1, 1.5]),
            ("sac", 0, [1.0, 1.4]),
            ("sac", 1, [1.4, 1.8]),
        ] {
            for (e, y) in aoi.into_iter().enumerate() {
                rows.push((scheme, 100 + e as i64, run, y));
            }
        }
        let df = df!(
            "scheme" => rows.iter().map(|r| r.0).collect::<Vec<_>>(),
            "seed" => rows.iter().map(|r| r.1).collect::<Vec<_>>(),
            "train_seed" => rows.iter().map(|r| r.2).collect::<Vec<_>>(),
            "k_users" => vec![6.0; rows.len()],
            "mean_aoi" => rows.iter().map(|r| r.3).collect::<Vec<_>>(),
        )
        .unwrap();
        let t = Table {
            df,
            path: "t.parquet".into(),
        };
        let md = gap_markdown(&t, "k_users", true).unwrap();
        let lines: Vec<&str> = md.lines().skip(2).collect();
        // Intervals over two episodes or two runs: t(1) · 0.2828 / √2 = 2.541.
        assert_eq!(
            lines,
            [
                "| lower bound (AoI) | 1.000 |",
                "| best known policy (AoI) | 1.300 (kf-lookahead) |",
                "| sandwich width | 0.300 ± 2.541 |",
                "| SAC (proposed) | +0.400 ± 2.541 (100 %) · +0.100 ± 2.541 |",
                "| KF-GREEDY (ours) | +0.400 ± 2.541 (100 %) · +0.100 ± 0.000 |",
                "| KF-LOOKAHEAD (ours) | +0.300 ± 2.541 (100 %) · best |",
            ],
            "{md}"
        );
        let sandwich = gap_markdown(&t, "k_users", false).unwrap();
        assert_eq!(sandwich.lines().count(), 5, "{sandwich}");
        assert!(md.starts_with(&sandwich), "{sandwich}");
    }

    #[test]
    fn paired_rows_follow_the_values_in_numeric_order_with_null_last_and_filters_apply() {
        // A parameter written as text (rician_k_db: a number or null), at two numbers of
        // users; the filter keeps K = 6.
        let df = df!(
            "scheme" => ["kf-greedy", "a2c", "kf-greedy", "a2c", "kf-greedy", "a2c", "kf-greedy", "a2c"],
            "seed" => [100i64, 100, 100, 100, 100, 100, 100, 100],
            "train_seed" => [-1i64, 0, -1, 0, -1, 0, -1, 0],
            "k_users" => [6.0, 6.0, 6.0, 6.0, 6.0, 6.0, 12.0, 12.0],
            "rician_k_db" => ["10", "10", "null", "null", "3", "3", "3", "3"],
            "mean_aoi" => [2.0, 1.5, 1.0, 1.25, 4.0, 2.5, 9.0, 1.0],
        )
        .unwrap();
        let t = Table {
            df,
            path: "t.parquet".into(),
        }
        .filtered("k_users=6")
        .unwrap();
        let md = paired_markdown(&t, "rician_k_db", "a2c", "kf-greedy").unwrap();
        let rows: Vec<&str> = md.lines().skip(2).collect();
        assert_eq!(
            rows,
            [
                "| 3 | -1.500 ± 0.000 | 1 paired episodes |",
                "| 10 | -0.500 ± 0.000 | 1 paired episodes |",
                "| null | +0.250 ± 0.000 | 1 paired episodes |"
            ],
            "{md}"
        );
    }
}
