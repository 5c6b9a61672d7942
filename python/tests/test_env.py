"""The Python package checked by Gymnasium's own checker and against the command line:
same seed, same actions -> the same per-slot physics as `uav-isac trace`."""

import os
import subprocess
import warnings

import gymnasium
import numpy as np
import polars as pl
import pytest

import uav_isac

BIN = os.environ.get("UAV_ISAC_BIN", "uav-isac")


def run(*args):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True)


def test_registered_env_passes_gymnasium_check_env_without_warnings():
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("uav_isac/Isac-v0", k_users=9, sigma_req_m=0.5)
    assert env.observation_space.shape == (5 * 9 + 14,)
    assert env.action_space.shape == (9 + 4,)
    assert env.observation_space.dtype == np.float32
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=True)
    assert not caught, [str(w.message) for w in caught]


def test_invalid_values_raise_value_error_with_the_cli_message():
    with pytest.raises(ValueError) as e:
        uav_isac.IsacEnv(k_users=0)
    cli = subprocess.run([BIN, "params", "--set", "k_users=0"], capture_output=True, text=True)
    assert cli.returncode != 0
    assert str(e.value) in cli.stderr
    with pytest.raises(ValueError, match="did you mean `sigma_req_m`"):
        uav_isac.IsacEnv(sigma_req=1.0)


def compare_with_trace(trace_path, slots):
    t = pl.read_parquet(trace_path).sort(["slot", "user"])
    k = t["user"].max() + 1
    assert len(slots) == t["slot"].max() + 1
    for n, info in enumerate(slots):
        rows = t.filter(pl.col("slot") == n).sort("user")
        with np.errstate(divide="ignore"):
            sinr_db = 10 * np.log10(rows["sinr"].to_numpy())
        assert np.allclose(info["sinr_db"], sinr_db, rtol=0, atol=1e-9), n
        assert np.array_equal(info["aoi"], rows["aoi"].to_numpy()), n
        assert info["sensed"] == bool(rows["sensed"][0]), n
        assert abs(info["snr_p_db"] - 10 * np.log10(rows["snr_p"][0])) < 1e-9, n
        assert np.array_equal(info["scheduled"], rows["scheduled"].to_numpy().astype(bool)), n
        assert len(info["aoi"]) == k


def test_a_baseline_episode_replays_the_cli_trace(tmp_path):
    out = tmp_path / "trace.parquet"
    run("trace", "--scheme", "kf-greedy", "--seed", "123", "--set", "k_users=5", "--out", str(out))
    env = uav_isac.IsacEnv(k_users=5)
    policy = uav_isac.Policy("kf-greedy")
    env.reset(seed=123)
    policy.reset(123)
    slots, done = [], False
    while not done:
        _, _, done, _, info = env.step_policy(policy)
        slots.append(info)
    compare_with_trace(out, slots)


def test_a_trained_policy_acts_through_step_as_the_cli_traces_it(tmp_path):
    run_dir = tmp_path / "run"
    run("train", "--algo", "sac", "--episodes", "3", "--seed", "1", "--set", "n_slots=10",
        "--hp", "hidden=[16,16]", "--hp", "learning_starts=10", "--hp", "batch_size=8",
        "--progress", "never", "--out", str(run_dir))
    out = tmp_path / "trace.parquet"
    run("trace", "--scheme", "sac", "--policy", str(run_dir), "--seed", "7", "--out", str(out))
    policy = uav_isac.Policy("sac", str(run_dir))
    env = uav_isac.IsacEnv(n_slots=10)
    obs, _ = env.reset(seed=7)
    slots, done = [], False
    while not done:
        obs, _, done, _, info = env.step(policy.act(obs))
        slots.append(info)
    compare_with_trace(out, slots)


def test_an_rsac_policy_steps_at_another_k_as_the_cli_traces_it(tmp_path):
    run_dir = tmp_path / "rsac"
    run("train", "--algo", "rsac", "--episodes", "2", "--set", "n_slots=10",
        "--hp", "k_users_train=[3,5]", "--hp", "batch_size=8", "--progress", "never",
        "--out", str(run_dir))
    out = tmp_path / "trace.parquet"
    run("trace", "--scheme", "rsac", "--policy", str(run_dir), "--seed", "7",
        "--set", "k_users=9", "--out", str(out))
    policy = uav_isac.Policy("rsac", str(run_dir))
    with pytest.raises(ValueError, match="step_policy"):
        policy.act(np.zeros(59, dtype=np.float32))
    env = uav_isac.IsacEnv(n_slots=10, k_users=9)
    env.reset(seed=7)
    policy.reset(7)
    slots, done = [], False
    while not done:
        _, _, done, _, info = env.step_policy(policy)
        slots.append(info)
    compare_with_trace(out, slots)


def test_evaluate_returns_the_cli_table(tmp_path):
    out = tmp_path / "eval.parquet"
    run("evaluate", "--scheme", "kf-rand", "--episodes", "7", "--set", "k_users=4", "--out", str(out))
    ours = uav_isac.evaluate("kf-rand", episodes=7, k_users=4)
    theirs = pl.read_parquet(out)
    assert ours.columns == theirs.columns
    for c in ours.columns:
        if c == "scheme":
            assert ours[c].to_list() == theirs[c].to_list()
        else:
            assert np.array_equal(ours[c].to_numpy(), theirs[c].to_numpy()), c


def test_a_schemes_settings_reach_it_as_on_the_cli(tmp_path):
    out = tmp_path / "eval.parquet"
    point = ["--set", "k_users=4", "--set", "rician_k_db=3", "--set", "n_slots=12"]
    run("evaluate", "--scheme", "kf-robust", "--episodes", "3", *point, "--set", "samples=8", "--out", str(out))
    ours = uav_isac.evaluate("kf-robust", episodes=3, k_users=4, rician_k_db=3, n_slots=12, settings={"samples": 8})
    theirs = pl.read_parquet(out)
    for c in ours.columns:
        assert ours[c].to_list() == theirs[c].to_list(), c
    default = uav_isac.evaluate("kf-robust", episodes=3, k_users=4, rician_k_db=3, n_slots=12)
    assert default["mean_aoi"].to_list() != ours["mean_aoi"].to_list(), "the setting changed nothing"
    with pytest.raises(ValueError, match="sampels"):
        uav_isac.evaluate("kf-robust", episodes=1, settings={"sampels": 8})
    with pytest.raises(ValueError, match="samples"):
        uav_isac.evaluate("kf-robust", episodes=1, settings={"samples": 0})
    with pytest.raises(ValueError, match="callable"):
        uav_isac.evaluate(lambda obs: [0.0] * 10, episodes=1, settings={"samples": 8})


def test_vector_env_matches_single_envs_and_autoresets_on_the_next_step():
    n, slots = 3, 4
    venv = uav_isac.IsacVectorEnv(n, n_slots=slots, k_users=3)
    singles = [uav_isac.IsacEnv(n_slots=slots, k_users=3) for _ in range(n)]
    obs, _ = venv.reset(seed=50)
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=50 + i)
        assert np.array_equal(obs[i], o)
    rng = np.random.default_rng(0)
    for t in range(slots):
        a = rng.uniform(-1, 1, size=(n, 3 + 4)).astype(np.float32)
        obs, rew, term, trunc, _ = venv.step(a)
        for i, e in enumerate(singles):
            o, r, d, _, _ = e.step(a[i])
            assert np.array_equal(obs[i], o) and r == rew[i] and d == term[i]
    assert term.all() and not trunc.any()
    # Next step: every sub-environment starts its next episode (seed + n), reward 0.
    obs, rew, term, trunc, _ = venv.step(np.zeros((n, 7), np.float32))
    assert (rew == 0).all() and not term.any()
    for i in range(n):
        o, _ = singles[i].reset(seed=50 + i + n)
        assert np.array_equal(obs[i], o)


def test_the_vector_env_is_a_gymnasium_vector_env():
    venv = uav_isac.IsacVectorEnv(2)
    assert isinstance(venv, gymnasium.vector.VectorEnv)
    obs, _ = venv.reset(seed=1)
    assert venv.observation_space.contains(obs)
    a = venv.action_space.sample()
    obs, *_ = venv.step(a)
    assert obs.shape == venv.observation_space.shape and obs.dtype == np.float32


def test_rgb_array_rendering_passes_check_env_with_warnings_as_errors():
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("uav_isac/Isac-v0", render_mode="rgb_array", k_users=6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.reset(seed=100)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    env.step(env.action_space.sample())
    second = env.render()
    assert second.shape == first.shape and not np.array_equal(first, second)
    # The same episode draws the same pixels.
    again = gymnasium.make("uav_isac/Isac-v0", render_mode="rgb_array", k_users=6)
    again.reset(seed=100)
    assert np.array_equal(again.render(), first)
    assert uav_isac.IsacEnv().render() is None
    with pytest.raises(ValueError, match="render_mode"):
        uav_isac.IsacEnv(render_mode="human")


def test_record_video_writes_a_video_or_says_what_it_needs(tmp_path):
    try:
        import moviepy  # noqa: F401  (RecordVideo encodes through moviepy)
    except ImportError:
        pytest.skip("gymnasium.wrappers.RecordVideo needs moviepy (pip install moviepy)")
    from gymnasium.wrappers import RecordVideo

    videos = tmp_path / "videos"
    env = RecordVideo(
        gymnasium.make("uav_isac/Isac-v0", render_mode="rgb_array", n_slots=10),
        str(videos),
        episode_trigger=lambda e: True,
        disable_logger=True,
    )
    env.reset(seed=3)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        done = terminated or truncated
    env.close()
    assert list(videos.glob("*.mp4")), list(videos.iterdir())


def test_the_vector_env_renders_one_frame_per_sub_environment():
    venv = uav_isac.IsacVectorEnv(3, render_mode="rgb_array")
    assert venv.metadata["render_modes"] == ["rgb_array"] and venv.metadata["render_fps"] > 0
    venv.reset(seed=7)
    frames = venv.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    assert all(f.dtype == np.uint8 and f.ndim == 3 for f in frames)
    assert not np.array_equal(frames[0], frames[1])
    assert uav_isac.IsacVectorEnv(2).render() is None


def test_the_layouts_name_every_entry_and_the_observation_means_what_they_say():
    k = 5
    env = uav_isac.IsacEnv(k_users=k)
    layout = uav_isac.obs_layout(k)
    covered = sorted(i for s in layout.values() for i in range(env.observation_space.shape[0])[s])
    assert covered == list(range(env.observation_space.shape[0]))
    assert sum(len(range(k + 4)[s]) for s in uav_isac.action_layout(k).values()) == k + 4
    obs, _ = env.reset(seed=100)
    for _ in range(6):
        obs, _, _, _, info = env.step(env.action_space.sample())
    assert obs[layout["user_aoi"]].shape == (k,)
    assert np.allclose(obs[layout["user_aoi"]], np.asarray(info["aoi"]) / 10.0)
    assert np.isclose(obs[layout["slot_fraction"]][0], 6 / 60)  # n_slots = 60, Table I
    assert set(uav_isac.obs_layout_docs(k)) == set(layout) | set(uav_isac.action_layout(k))


def test_evaluate_takes_a_callable_or_a_predict_object_on_the_same_episodes(tmp_path):
    run_dir = tmp_path / "run"
    run("train", "--algo", "sac", "--episodes", "3", "--seed", "1", "--set", "n_slots=10",
        "--hp", "hidden=[16,16]", "--hp", "learning_starts=10", "--hp", "batch_size=8",
        "--progress", "never", "--out", str(run_dir))
    reference = uav_isac.evaluate(str(run_dir), episodes=4, n_slots=10)
    policy = uav_isac.Policy("sac", str(run_dir))

    class Predictor:  # Stable-Baselines3's interface
        def predict(self, obs, deterministic=False):
            assert deterministic
            return policy.act(obs), None

    for agent in (policy.act, Predictor()):
        ours = uav_isac.evaluate(agent, episodes=4, scheme="mine", n_slots=10)
        assert ours["scheme"].to_list() == ["mine"] * 4
        for c in reference.columns:
            if c != "scheme":
                assert np.array_equal(ours[c].to_numpy(), reference[c].to_numpy()), c


@pytest.mark.parametrize(
    "bad, needle",
    [
        (lambda obs: np.zeros(3, dtype=np.float32), "returned 3 numbers; the action has K + 4 = 10"),
        (lambda obs: np.full(10, np.nan, dtype=np.float32), "non-finite"),
        (lambda obs: "left", "not a sequence"),
        (lambda obs: np.zeros((2, 5), dtype=np.float32), "ndarray of shape (2, 5), not a sequence of 10"),
    ],
)
def test_a_bad_callable_is_one_error_naming_episode_and_slot(bad, needle):
    with pytest.raises(ValueError, match="episode seed 100, slot 0") as e:
        uav_isac.evaluate(bad, episodes=2)
    assert needle in str(e.value)


def test_a_missing_run_directory_is_said_to_be_missing(tmp_path):
    missing = str(tmp_path / "no-such-run")
    with pytest.raises(ValueError, match="no such run directory"):
        uav_isac.evaluate(missing, episodes=1)
    with pytest.raises(ValueError, match="no such directory"):
        uav_isac.Policy("sac", missing)


def test_an_exception_in_the_callable_is_the_cause(tmp_path):
    calls = []

    def flaky(obs):
        calls.append(1)
        if len(calls) == 4:
            raise RuntimeError("boom")
        return np.zeros(10, dtype=np.float32)

    with pytest.raises(ValueError, match="episode seed 100, slot 3: boom") as e:
        uav_isac.evaluate(flaky, episodes=2)
    assert isinstance(e.value.__cause__, RuntimeError)
