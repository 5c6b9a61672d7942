"""A well-known RL library trains on the environment: Stable-Baselines3's own env checker, then
PPO and SAC for a few hundred steps each, through the vector env too. Stable-Baselines3 pulls
in PyTorch (several GB), so `make test` leaves it out and this module skips; `make test-sb3`
runs it in a virtual environment of its own."""

import warnings

import gymnasium
import numpy as np
import pytest

import uav_isac

sb3 = pytest.importorskip("stable_baselines3")


def test_sb3_env_checker_passes():
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(uav_isac.IsacEnv(k_users=4), warn=True)
    assert not [w for w in caught if "stable_baselines3" in str(w.filename)], [
        str(w.message) for w in caught
    ]


@pytest.mark.parametrize("algo", ["PPO", "SAC"])
def test_sb3_trains_a_few_hundred_steps_and_acts(algo):
    env = gymnasium.make("uav_isac/Isac-v0", k_users=4)
    kwargs = dict(policy_kwargs=dict(net_arch=[32, 32]), seed=0, device="cpu")
    if algo == "PPO":
        model = sb3.PPO("MlpPolicy", env, n_steps=128, batch_size=64, n_epochs=2, **kwargs)
    else:
        model = sb3.SAC("MlpPolicy", env, learning_starts=100, batch_size=64, **kwargs)
    model.learn(total_timesteps=300)
    obs, _ = env.reset(seed=100)
    total, steps = 0.0, 0
    while steps < 1000:
        steps += 1
        action, _ = model.predict(obs, deterministic=True)
        assert env.action_space.contains(action.astype(np.float32))
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        if terminated or truncated:
            break
    assert terminated and not truncated and steps == 60, steps  # n_slots (Table I)
    assert np.isfinite(total)
    assert np.all(np.asarray(info["aoi"]) >= 1)


def test_a_trained_ppo_joins_the_smoke_record_and_its_figures(tmp_path):
    """A tiny PPO per K, put in a two-point users sweep at the smoke profile by
    `uav_isac.evaluate_sweep`: the merged table, the AoI figure and the summary hold it."""
    import os
    import subprocess

    import polars as pl

    bin_ = os.environ.get("UAV_ISAC_BIN", "uav-isac")
    sweep = tmp_path / "users.yaml"
    sweep.write_text(
        "name: users\nbase:\n  n_slots: 10\naxes:\n  k_users: [3, 4]\nschemes: [kf-greedy, bound]\n"
    )
    results, figures = tmp_path / "results", tmp_path / "figures"
    subprocess.run([bin_, "sweep", str(sweep), "--profile", "smoke", "--results", str(results)], check=True)

    def make_policy(point):
        env = gymnasium.make("uav_isac/Isac-v0", k_users=point["k_users"], n_slots=10)
        model = sb3.PPO("MlpPolicy", env, n_steps=64, batch_size=32, n_epochs=1, seed=0, device="cpu",
                        policy_kwargs=dict(net_arch=[16, 16]))
        return model.learn(total_timesteps=128)

    out = uav_isac.evaluate_sweep(sweep, make_policy, "ppo-mine", "PPO (mine)", results, profile="smoke")
    assert out["evaluated"] == 2
    table = pl.read_parquet(results / "users.parquet")
    assert table.filter(pl.col("scheme") == "ppo-mine").height == 2 * 3
    subprocess.run([bin_, "figures", "--results", str(results), "--out", str(figures)], check=True)
    assert "PPO (mine)" in (figures / "aoi_vs_users.svg").read_text()
    summary = subprocess.run(
        [bin_, "summary", "users", "--param", "k_users", "--results", str(results)],
        check=True, capture_output=True, text=True,
    ).stdout
    assert "PPO (mine)" in summary
