"""Every Python snippet of README.md and docs/PYTHON.md runs as written (the blocks of one page
share a namespace, in order), from the repository's root, writing only into results/smoke.
A block that needs Stable-Baselines3 skips where it is not installed (`make test-sb3` has it)."""

import importlib.util
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def blocks(page):
    text = (ROOT / page).read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


@pytest.mark.parametrize("page", ["README.md", "docs/PYTHON.md"])
def test_every_snippet_runs_as_written(page, monkeypatch):
    found = blocks(page)
    assert found, f"{page} has no Python snippet"
    monkeypatch.chdir(ROOT)
    before = {p for p in (ROOT / "results").rglob("*") if "smoke" not in p.parts}
    namespace = {}
    for i, code in enumerate(found):
        needs_sb3 = re.search(r"^\s*(from|import) stable_baselines3", code, flags=re.M)
        if needs_sb3 and importlib.util.find_spec("stable_baselines3") is None:
            continue
        exec(compile(code, f"{page} snippet {i + 1}", "exec"), namespace)
    after = {p for p in (ROOT / "results").rglob("*") if "smoke" not in p.parts}
    assert after == before, f"{page}'s snippets wrote outside results/smoke: {sorted(after - before)}"


def test_obs_parts_refuses_an_observation_of_another_k():
    import gymnasium
    import uav_isac

    env = gymnasium.make("uav_isac/Isac-v0", k_users=9)
    obs, _ = env.reset(seed=100)
    assert len(uav_isac.obs_parts(obs, 9)["user_aoi"]) == 9
    with pytest.raises(ValueError, match="not one of K = 6 users"):
        uav_isac.obs_parts(obs, 6)
