#!/usr/bin/env python3
"""Which mjData arrays differ between the two exact starts of a task, after mj_forward at qpos0:
(a) the shared generator's: env.reset(seed=0) (noisy pose, mj_forward), then set_state(qpos0, 0);
(b) the fixed one: the same, with mj_resetData before set_state.
Anything listed besides timers carries history into the first mj_step.

Usage: gymref/bin/python scripts/exactness/start_state_fields.py [Ant-v4]
"""
import sys
import warnings

warnings.filterwarnings("ignore")
import gymnasium as gym
import mujoco
import numpy as np


def start(env_id, reset_data):
    env = gym.make(env_id)
    u = env.unwrapped
    env.reset(seed=0)
    if reset_data:
        mujoco.mj_resetData(u.model, u.data)
    u.set_state(u.init_qpos.copy(), u.init_qvel.copy())
    return u.data


def arrays(d):
    out = {}
    for n in dir(d):
        if n.startswith("_"):
            continue
        try:
            v = getattr(d, n)
        except Exception:
            continue
        if isinstance(v, np.ndarray):
            out[n] = v.copy()
    return out


def main():
    env_id = sys.argv[1] if len(sys.argv) > 1 else "Ant-v4"
    a, b = start(env_id, False), start(env_id, True)
    fa, fb = arrays(a), arrays(b)
    print(f"{env_id}: nefc {a.nefc} vs {b.nefc}, solver iterations {a.solver_iter} vs {b.solver_iter}")
    for n in sorted(fa):
        x, y = fa[n], fb[n]
        if x.shape == y.shape and x.size and not np.array_equal(x, y):
            print(f"  {n:<16} {str(x.shape):<10} max |Δ| {np.max(np.abs(x.astype(float) - y.astype(float))):.3e}")


if __name__ == "__main__":
    main()
