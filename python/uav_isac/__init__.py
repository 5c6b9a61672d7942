"""uav-isac for Python: the UAV-ISAC Age-of-Information environment of uav-isac (Rust) as a
Gymnasium environment, with the paper's baselines, our heuristics and trained policies.

    import gymnasium, uav_isac
    env = gymnasium.make("uav_isac/Isac-v0", k_users=9, sigma_req_m=0.5)

Every parameter of ``uav-isac params`` is a keyword (``uav_isac.parameters()`` lists them with
units); an invalid value raises ``ValueError`` with the command line's message.
"""

from gymnasium.envs.registration import register

from ._core import Policy, parameters, schemes
from ._core import evaluate as _evaluate
from .env import IsacEnv, IsacVectorEnv

__all__ = ["IsacEnv", "IsacVectorEnv", "Policy", "evaluate", "parameters", "schemes"]

register(id="uav_isac/Isac-v0", entry_point="uav_isac.env:IsacEnv")


def evaluate(scheme_or_run_dir, episodes=100, threads=None, **params):
    """Evaluate a scheme name (``"kf-greedy"``) or a run directory written by ``uav-isac train``
    on the evaluation episodes 100, 101, ... exactly as ``uav-isac evaluate --out`` does.

    Returns the per-episode table (scheme, seed, mean_aoi, mean_sinr_db, mean_snr_p_db,
    frac_sensed, frac_sinr_ok, episode_return) as a polars DataFrame, else a pandas one, else a
    dict of lists when neither is installed.
    """
    import os

    scheme, run_dir = str(scheme_or_run_dir), None
    if os.path.isdir(scheme):
        run_dir = scheme
        scheme = _algo_of_run(run_dir)
    table = _evaluate(scheme, run_dir, episodes, threads, **params)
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
