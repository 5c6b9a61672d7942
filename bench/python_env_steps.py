"""Environment steps per second from Python, one thread: the single env (`uav_isac.IsacEnv`,
what `gymnasium.make("uav_isac/Isac-v0")` wraps) and the vector env of 16 copies stepped inside
Rust, with uniform-random actions drawn beforehand (so the figure is the environment's, not the
sampler's). The Rust-only figure for comparison is `uav-isac bench env`.

    python bench/python_env_steps.py [--steps 200000] [--runs 5]   # needs the package installed
"""

import argparse
import statistics
import time

import numpy as np

import uav_isac


def single(steps, rng):
    env = uav_isac.IsacEnv()
    actions = rng.uniform(-1, 1, (4096,) + env.action_space.shape).astype(np.float32)
    env.reset(seed=0)
    start = time.perf_counter()
    for t in range(steps):
        _, _, terminated, truncated, _ = env.step(actions[t % 4096])
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def vector(steps, n, rng):
    env = uav_isac.IsacVectorEnv(n)
    actions = rng.uniform(-1, 1, (256,) + env.action_space.shape).astype(np.float32)
    env.reset(seed=0)
    calls = steps // n
    start = time.perf_counter()
    for t in range(calls):
        env.step(actions[t % 256])
    return calls * n / (time.perf_counter() - start)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    s = statistics.median(single(args.steps, rng) for _ in range(args.runs))
    v = statistics.median(vector(args.steps, 16, rng) for _ in range(args.runs))
    print(f"python_env_steps_per_s {s:.0f}")
    print(f"python_vector16_env_steps_per_s {v:.0f}")


if __name__ == "__main__":
    main()
