//! The committed tuning searches (results/tuning/) that the record's planners use must choose
//! what the record runs, and inside their grids: KF-ROBUST's miss cost (written by `cargo run
//! --release -p uav-isac-sim --example tune_kf_robust`), and the planners' margins at the
//! mild-acceleration point (`scripts/tune_planner_margins.sh`, sweeps/mild_accel.yaml). The
//! older mismatch and moonshot margin traces predate this check; their sensing margin sits at
//! the 10 dB edge under Swerling I and docs/REPRODUCTION.md says so.

use uav_isac_sim::baselines::kf_robust::RobustConfig;

fn trace(name: &str) -> Vec<Vec<String>> {
    let path = format!("{}/../../results/tuning/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("the committed tuning trace");
    text.lines()
        .skip(1)
        .map(|l| l.split('\t').map(str::to_string).collect())
        .collect()
}

/// The distinct values of column `col`, sorted, and the index of `value` among them.
fn position(rows: &[Vec<String>], col: usize, value: f64) -> (usize, usize) {
    let mut values: Vec<f64> = rows.iter().map(|r| r[col].parse().unwrap()).collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let i = values
        .iter()
        .position(|&v| v == value)
        .expect("the value is on the grid");
    (i, values.len())
}

#[test]
fn kf_robusts_miss_cost_is_the_interior_optimum_of_its_committed_search() {
    let rows = trace("kf_robust.tsv");
    // Mean over the points of each grid value.
    let mut by_value: Vec<(f64, f64, usize)> = Vec::new();
    for r in &rows {
        let (value, mean): (f64, f64) = (r[1].parse().unwrap(), r[2].parse().unwrap());
        match by_value.iter_mut().find(|(v, _, _)| *v == value) {
            Some(e) => {
                e.1 += mean;
                e.2 += 1;
            }
            None => by_value.push((value, mean, 1)),
        }
    }
    by_value.sort_by(|a, b| a.0.total_cmp(&b.0));
    let points = by_value[0].2;
    assert!(
        points >= 2 && by_value.iter().all(|e| e.2 == points),
        "{by_value:?}"
    );
    let best = (0..by_value.len())
        .min_by(|&a, &b| by_value[a].1.total_cmp(&by_value[b].1))
        .unwrap();
    assert!(
        best > 0 && best + 1 < by_value.len(),
        "the optimum {} sits at the grid's edge: widen the grid",
        by_value[best].0
    );
    assert_eq!(
        by_value[best].0,
        RobustConfig::default().miss_cost_per_user,
        "the default is not the search's optimum"
    );
}

#[test]
fn the_mild_acceleration_margins_are_the_interior_optimum_the_sweep_runs() {
    // Columns: k_users, point, SINR margin, sensing margin, mean AoI, ci95.
    let rows = trace("mild_accel_margins.tsv");
    let best = rows
        .iter()
        .min_by(|a, b| {
            let m = |r: &Vec<String>| r[4].parse::<f64>().unwrap();
            m(a).total_cmp(&m(b))
        })
        .unwrap();
    let (sinr, sensing): (f64, f64) = (best[2].parse().unwrap(), best[3].parse().unwrap());
    // sweeps/mild_accel.yaml leaves both at their defaults.
    let d = uav_isac_sim::baselines::kf_greedy::PlannerMargins::default();
    assert_eq!(
        (sinr, sensing),
        (d.planner_sinr_margin_db, d.planner_sensing_margin_db)
    );
    let sweep = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../sweeps/mild_accel.yaml"
    ))
    .unwrap();
    assert!(
        !sweep.contains("\nplanner_") && !sweep.contains(" planner_"),
        "{sweep}"
    );
    // The sensing margin is inside its grid; the SINR margin is 0, its physical floor (the
    // channels are exact without fading, so a negative margin only serves users who fail).
    let (i, n) = position(&rows, 3, sensing);
    assert!(
        i > 0 && i + 1 < n,
        "sensing margin {sensing} at the grid's edge ({i} of {n})"
    );
    assert_eq!(sinr, 0.0);
}
