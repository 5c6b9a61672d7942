"""A policy of the user's own in our record: `uav_isac.evaluate_sweep` writes its job files,
declares it, and the command line's merge, figures and docs then show it beside ours."""

import os
import subprocess

import numpy as np
import polars as pl
import pytest

import uav_isac

BIN = os.environ.get("UAV_ISAC_BIN", "uav-isac")

# A sweep named `users` (so `figures` draws aoi_vs_users and aoi_gap_vs_users from it) at the
# smoke profile: 2 points, 3 evaluation episodes each, no training.
SWEEP = """\
name: users
base:
  n_slots: 10
axes:
  k_users: [3, 4]
schemes: [kf-greedy, bound]
"""


def run(*args):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True)


def hover(point):
    """A policy that stays put and splits power evenly (a valid action at any K)."""
    k = point["k_users"]
    return lambda obs: np.zeros(k + 4, dtype=np.float32)


@pytest.fixture
def record(tmp_path):
    sweep = tmp_path / "users.yaml"
    sweep.write_text(SWEEP)
    results = tmp_path / "results"
    run("sweep", str(sweep), "--profile", "smoke", "--results", str(results), "--jobs", "1")
    return sweep, results


def test_an_external_policy_joins_the_tables_figures_and_later_merges(record, tmp_path):
    sweep, results = record
    seen = []

    def make_policy(point):
        seen.append(dict(point))
        return hover(point)

    out = uav_isac.evaluate_sweep(
        sweep, make_policy, scheme="hover-mine", label="Hover (mine)", results=results, profile="smoke"
    )
    assert out["evaluated"] == 2 and out["already_done"] == 0
    assert sorted(p["k_users"] for p in seen) == [3, 4]
    table = pl.read_parquet(results / "users.parquet")
    mine = table.filter(pl.col("scheme") == "hover-mine")
    assert mine.height == 2 * 3
    assert sorted(mine["k_users"].unique().to_list()) == [3.0, 4.0]
    # The same episodes as the schemes of the sweep: seeds 100, 101, 102 at each point.
    greedy = table.filter(pl.col("scheme") == "kf-greedy")
    assert sorted(mine["seed"].to_list()) == sorted(greedy["seed"].to_list())
    # Against the evaluation of the same callable at the same parameters.
    direct = uav_isac.evaluate(hover({"k_users": 3}), episodes=3, n_slots=10, k_users=3)
    ours = mine.filter(pl.col("k_users") == 3).sort("seed")
    assert ours["mean_aoi"].to_list() == list(direct["mean_aoi"])
    assert "hover-mine" in (results / "external.yaml").read_text()

    # A second call keeps what is done; the command line's merge keeps the rows.
    again = uav_isac.evaluate_sweep(sweep, make_policy, "hover-mine", "Hover (mine)", results, "smoke")
    assert again["evaluated"] == 0 and again["already_done"] == 2
    run("sweep", str(sweep), "--profile", "smoke", "--results", str(results), "--jobs", "1")
    assert pl.read_parquet(results / "users.parquet").filter(pl.col("scheme") == "hover-mine").height == 6

    figures = tmp_path / "figures"
    run("figures", "--results", str(results), "--out", str(figures))
    for name in ["aoi_vs_users", "aoi_gap_vs_users"]:
        assert "Hover (mine)" in (figures / f"{name}.svg").read_text(), name
    summary = run("summary", "users", "--param", "k_users", "--results", str(results)).stdout
    assert "Hover (mine)" in summary and "KF-GREEDY" in summary

    # A scheme in a table that is neither registered nor declared is an error, not dropped.
    (results / "external.yaml").unlink()
    bad = subprocess.run(
        [BIN, "summary", "users", "--param", "k_users", "--results", str(results)],
        capture_output=True,
        text=True,
    )
    assert bad.returncode != 0 and "unknown scheme `hover-mine`" in bad.stderr, bad.stderr


def test_a_bad_name_or_a_failing_policy_is_one_clear_error_and_merges_nothing(record):
    sweep, results = record
    before = (results / "users.parquet").read_bytes()
    with pytest.raises(ValueError, match="registered scheme"):
        uav_isac.evaluate_sweep(sweep, hover, "kf-greedy", "Mine", results, "smoke")
    with pytest.raises(ValueError, match="lowercase"):
        uav_isac.evaluate_sweep(sweep, hover, "My PPO", "Mine", results, "smoke")

    def nan_at_k4(point):
        k = point["k_users"]
        return lambda obs: np.full(k + 4, np.nan if k == 4 else 0.0, dtype=np.float32)

    with pytest.raises(ValueError, match=r"k_users=4.*seed 100, slot 0.*non-finite"):
        uav_isac.evaluate_sweep(sweep, nan_at_k4, "nan-mine", "NaN (mine)", results, "smoke")
    assert (results / "users.parquet").read_bytes() == before
    assert not (results / "external.yaml").exists()
