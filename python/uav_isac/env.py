"""Gymnasium wrappers of the Rust environments (`uav_isac._core.Env`, `_core.VecEnv`).

Observations are the scaled state of Eq. (state_vec) (docs/MODEL.md, "Observation scaling"),
float32 of length 5K + 14; actions are float32 in [-1, 1]^(K+4) (docs/MODEL.md, "Action").
An episode is `n_slots` slots and ends terminated (there is no time-limit truncation).
"""

import numpy as np
import gymnasium
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core

#: Frames per second a video of the environment plays at (`RecordVideo` reads it).
_RENDER_FPS = 6


def _check_render_mode(render_mode, modes):
    if render_mode is not None and render_mode not in modes:
        raise ValueError(f"render_mode={render_mode!r}: valid modes are None and {modes}")


#: Episode seeds drawn when `reset` gets none: below 2**62, away from the evaluation seeds
#: 100..199 only by chance, like any seed a user passes.
_SEED_BOUND = 2**62


def _spaces(core):
    low, high = core.observation_bounds()
    obs = spaces.Box(low, high, dtype=np.float32)
    act = spaces.Box(-1.0, 1.0, shape=(core.act_dim,), dtype=np.float32)
    return obs, act


class IsacEnv(gymnasium.Env):
    """The UAV-ISAC MDP of Section III-B; keywords are the parameters of `uav-isac params`.

    ``reset(seed=s)`` starts the same episode (layout, target path, noise) as seed ``s`` in
    ``uav-isac evaluate`` / ``trace``. ``info`` carries the slot's physics: per-user ``aoi``,
    ``sinr_db``, ``scheduled``, ``rho_users``; ``rho_target``, ``snr_p_db``, ``sensed``; the
    ``uav``, ``target``, ``beam`` and ``measurement`` positions (m), the KF state ``kf``
    [x, y, vx, vy] and the users' positions.

    ``render_mode="rgb_array"``: ``render()`` returns the current state as an (H, W, 3) uint8
    frame (640 × 720 pixels: the area with target, Kalman estimate and its 1-σ ellipse, UAV path,
    users coloured by age with the served ones ringed, beams, and the slot's numbers). With
    ``render_mode=None`` (the default) nothing is kept for frames and stepping costs the same.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": _RENDER_FPS}

    def __init__(self, render_mode=None, **params):
        _check_render_mode(render_mode, self.metadata["render_modes"])
        self._core = _core.Env(**params)
        self.observation_space, self.action_space = _spaces(self._core)
        self.episode_seed = None
        self.render_mode = render_mode
        if render_mode == "rgb_array":
            self._core.enable_render()

    @property
    def params_yaml(self):
        """The resolved parameters as YAML."""
        return self._core.params_yaml

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, _SEED_BOUND))
        self.episode_seed = int(seed)
        obs = self._core.reset(self.episode_seed)
        return obs, {"seed": self.episode_seed}

    def step(self, action):
        action = np.asarray(action, dtype=np.float32).reshape(-1)
        return self._core.step(action)

    def step_policy(self, policy):
        """One slot decided by a `uav_isac.Policy` (a baseline acts on the environment's state;
        call ``policy.reset(seed)`` at the start of each episode, as ``evaluate`` does)."""
        return self._core.step_policy(policy)

    def time_average_aoi(self):
        """The episode's time-averaged AoI so far (the evaluation's `mean_aoi`)."""
        return self._core.time_average_aoi()

    def render(self):
        """The current frame (``render_mode="rgb_array"``), else None."""
        if self.render_mode == "rgb_array":
            return self._core.render()
        return None


class IsacVectorEnv(VectorEnv):
    """N copies of `IsacEnv` stepped in one call inside Rust, the GIL released, with
    Gymnasium's next-step autoreset. ``reset(seed=s)`` gives sub-environment i seed ``s + i``;
    after an episode ends, that sub-environment's next seed is its last seed + N."""

    metadata = {
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": ["rgb_array"],
        "render_fps": _RENDER_FPS,
    }

    def __init__(self, num_envs, render_mode=None, **params):
        _check_render_mode(render_mode, self.metadata["render_modes"])
        self._core = _core.VecEnv(num_envs, **params)
        self.render_mode = render_mode
        if render_mode == "rgb_array":
            self._core.enable_render()
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = _spaces(self._core)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, _SEED_BOUND))
        return self._core.reset(int(seed)), {}

    def step(self, actions):
        actions = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, -1)
        obs, rewards, terminated, truncated, mean_aoi = self._core.step(actions)
        return obs, rewards, terminated, truncated, {"mean_aoi": mean_aoi}

    def render(self):
        """One frame per sub-environment, a tuple of (H, W, 3) uint8 arrays, as Gymnasium's
        vector environments return them (``render_mode="rgb_array"``), else None."""
        if self.render_mode == "rgb_array":
            return tuple(self._core.render())
        return None
