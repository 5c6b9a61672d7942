"""uav-isac for Python: the UAV-ISAC Age-of-Information environment of uav-isac (Rust) as a
Gymnasium environment, with the paper's baselines, our heuristics and trained policies.

    import gymnasium, uav_isac
    env = gymnasium.make("uav_isac/Isac-v0", k_users=9, sigma_req_m=0.5)

Every parameter of ``uav-isac params`` is a keyword (``uav_isac.parameters()`` lists them with
units); an invalid value raises ``ValueError`` with the command line's message.
"""

from gymnasium.envs.registration import register

from ._core import Policy, parameters, schemes
from ._core import action_layout as _action_layout
from ._core import evaluate as _evaluate
from ._core import evaluate_callable as _evaluate_callable
from ._core import evaluate_sweep as _evaluate_sweep
from ._core import observation_layout as _observation_layout
from .env import IsacEnv, IsacVectorEnv

__all__ = [
    "IsacEnv",
    "IsacVectorEnv",
    "Policy",
    "action_layout",
    "evaluate",
    "evaluate_sweep",
    "obs_layout",
    "parameters",
    "schemes",
    "obs_parts",
]

register(id="uav_isac/Isac-v0", entry_point="uav_isac.env:IsacEnv")


def _slices(parts):
    return {name: slice(start, start + count * stride, stride) for name, start, count, stride, _ in parts}


def obs_layout(k_users):
    """The observation's named parts at ``k_users`` users: a dict of name -> ``slice``, so
    ``obs[layout["user_aoi"]]`` is the K users' scaled ages. Per-user features are strided
    slices (user k's five features are consecutive). Names, in order: ``uav_xy``,
    ``user_distance``, ``user_azimuth``, ``user_elevation``, ``user_sinr_margin``,
    ``user_aoi``, ``kf_xy``, ``kf_velocity``, ``snr_p_margin``, ``kf_variance``,
    ``kf_variance_total``, ``mean_aoi``, ``slot_fraction`` (scalings: docs/MODEL.md,
    "Observation scaling"; ``obs_layout_docs`` says each in words)."""
    return _slices(_observation_layout(k_users))


def obs_parts(obs, k_users):
    """The named parts of observation ``obs`` made at ``k_users`` users, as ``obs_layout``
    gives them (a dict of name -> array). An observation whose length is not that of K users
    (5K + 14 entries) raises ``ValueError`` naming both, instead of slicing it at the wrong
    places."""
    expected = 5 * k_users + 14
    if len(obs) != expected:
        raise ValueError(
            f"an observation of {len(obs)} entries is not one of K = {k_users} users "
            f"(5K + 14 = {expected}): pass the K it was made at"
        )
    return {name: obs[part] for name, part in obs_layout(k_users).items()}


def action_layout(k_users):
    """The action's K + 4 parts at ``k_users`` users, as ``obs_layout``: ``move`` (2),
    ``sense_logit`` (1), ``user_logits`` (K), ``schedule_threshold`` (1), each in [-1, 1]."""
    return _slices(_action_layout(k_users))


def obs_layout_docs(k_users):
    """What each part of ``obs_layout`` (and ``action_layout``) holds, in words."""
    return {name: doc for name, _, _, _, doc in _observation_layout(k_users) + _action_layout(k_users)}


def _table(table):
    try:
        import polars

        return polars.DataFrame(table)
    except ImportError:
        pass
    try:
        import pandas

        return pandas.DataFrame(table)
    except ImportError:
        return table


def evaluate(policy, episodes=100, threads=None, scheme=None, settings=None, **params):
    """Evaluate on the evaluation episodes 100, 101, ... exactly as ``uav-isac evaluate --out``
    does: ``policy`` is a scheme name (``"kf-greedy"``), a run directory written by
    ``uav-isac train``, any callable ``obs -> action`` (a float32 array of ``obs_layout`` in,
    K + 4 numbers of ``action_layout`` out), or any object with Stable-Baselines3's
    ``predict(obs, deterministic=True)``.

    Returns the per-episode table (scheme, seed, mean_aoi, mean_sinr_db, mean_snr_p_db,
    frac_sensed, frac_sinr_ok, episode_return) as a polars DataFrame, else a pandas one, else a
    dict of lists when neither is installed. ``scheme`` names a callable's rows (default
    ``"custom"``). ``settings`` is a named baseline's own settings as a dict, as
    ``uav-isac evaluate --settings`` reads them (``{"budget": 3}`` for ``"kf-search"``; the
    keys are in docs/USAGE.md, "Scheme settings"); an unknown key or a value out of its range
    raises ``ValueError`` naming it. A callable that raises, returns the wrong length or a non-finite number
    raises one ``ValueError`` naming the episode and the slot.
    """
    import os

    policy = _as_callable(policy)
    if callable(policy):
        if settings:
            raise ValueError("settings are a named scheme's; a callable policy has none")
        return _table(_evaluate_callable(policy, scheme or "custom", episodes, **params))
    name, run_dir = str(policy), None
    if os.path.isdir(name):
        run_dir = name
        name = _algo_of_run(run_dir)
    elif os.sep in name or "/" in name:
        raise ValueError(f"policy {name!r}: no such run directory (uav-isac train --out DIR writes one)")
    return _table(_evaluate(name, run_dir, episodes, threads, settings, **params))


def _as_callable(policy):
    """A Stable-Baselines3 model (anything with ``predict``) as a callable ``obs -> action``;
    anything else as it is."""
    if hasattr(policy, "predict") and not isinstance(policy, Policy):
        model = policy
        return lambda obs: model.predict(obs, deterministic=True)[0]
    return policy


def evaluate_sweep(sweep, make_policy, scheme, label, results="results", profile="quick", force=False):
    """Put your own policy in our tables and figures: evaluate ``make_policy(point)`` at every
    grid point of sweep file ``sweep`` on the evaluation episodes of ``profile`` (the episodes
    every scheme of the sweep is evaluated on), as scheme ``scheme`` with legend label
    ``label``.

    ``point`` is a dict of the point's swept values, and ``k_users`` always (the observation
    and action sizes depend on it: ``obs_layout(point["k_users"])``). ``make_policy`` returns
    a callable ``obs -> action`` or a Stable-Baselines3 model, as ``evaluate`` takes.

    Each point's result is written to ``<results>/jobs/<id>.parquet`` as a sweep job's is
    (its id hashes the point's parameters, the scheme name and the episodes), the scheme is
    declared in ``<results>/external.yaml`` and the sweep's tables are merged, so
    ``uav-isac figures``, ``summary`` and ``docs`` show it beside ours, drawn with an
    automatic style; later merges (``uav-isac sweep``, ``collect``) keep it. A point already
    evaluated is kept unless ``force``. ``scheme`` is lowercase letters, digits and ``-``,
    not a registered scheme's name.

    Returns a dict: ``evaluated`` and ``already_done`` (points), ``tables`` (the merge's
    lines). A policy that raises, returns the wrong length or a non-finite number raises one
    ``ValueError`` naming the point, the episode and the slot; the points evaluated before it
    are kept, and the tables are not merged.
    """
    return _evaluate_sweep(
        str(sweep),
        lambda point: _as_callable(make_policy(point)),
        scheme,
        label,
        str(results),
        profile,
        force,
    )


def _algo_of_run(run_dir):
    """The algorithm (sac or a2c) recorded in a run directory's config.yaml."""
    import os

    path = os.path.join(run_dir, "config.yaml")
    if not os.path.isfile(path):
        raise ValueError(
            f"invalid parameter `policy` = {run_dir}: not a run directory (no config.yaml; "
            "`uav-isac train --out DIR` writes one)"
        )
    with open(path) as f:
        for line in f:
            if line.startswith("algo:"):
                return line.split(":", 1)[1].strip()
    raise ValueError(f"{path}: no `algo` entry")
