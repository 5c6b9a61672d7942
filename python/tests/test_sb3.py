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
