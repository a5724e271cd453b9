#!/usr/bin/env python3
"""Stable-Baselines3 PPO with CnnPolicy (NatureCNN: 32x8x8/4, 64x4x4/2, 64x3x3/1, dense 512,
shared by policy and value) on MiniWorld-OneRoom-v0, one thread, for `mujoco-train bench
pixels`: prints one JSON line {"what": "sb3-ppo", "steps_per_s", "rollout_s", "update_s",
"peak_rss_mib"}.

Settings as the harness's PPO on OneRoom (Table A.5): 2048 steps per iteration, 4 epochs of
minibatches of 64, lr 3e-4 (linear decay), clip 0.2, gamma 0.99, lambda 0.95, entropy 0.1,
vf_coef 1, no gradient clipping. MiniWorld's own 3 actions (the harness's default has 4).
Usage: PYGLET_HEADLESS=true PYTHON sb3_ppo_miniworld_bench.py ITERATIONS   (exit code 3: missing)
Set-up: a venv with `pip install miniworld stable-baselines3` (headless through Mesa's EGL).
Self-contained on purpose: `mujoco-train bench` embeds this file and runs it with `python -c`,
so it repeats the rollout-timing callback of its sibling script rather than importing it.
"""
import json
import resource
import sys
import time
import warnings

warnings.filterwarnings("ignore")

try:
    import torch
    # torch.optim imports torch._dynamo and triton lazily; triton's LLVM loaded after Mesa's
    # llvmpipe (the GL context of the env) segfaults, so load it first.
    import torch._dynamo  # noqa: F401
    import gymnasium as gym
    import miniworld  # noqa: F401  (registers MiniWorld-*)
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
except ImportError as e:  # the caller prints this and skips the row
    print(f"missing: {e}", file=sys.stderr)
    sys.exit(3)

iterations = int(sys.argv[1])
torch.set_num_threads(1)


class Timer(BaseCallback):
    """Seconds spent collecting rollouts (the rest of learn() is the update)."""

    def __init__(self):
        super().__init__()
        self.rollout_s = 0.0
        self._t = 0.0

    def _on_rollout_start(self):
        self._t = time.perf_counter()

    def _on_rollout_end(self):
        self.rollout_s += time.perf_counter() - self._t

    def _on_step(self):
        return True


env = gym.make("MiniWorld-OneRoom-v0")
steps = iterations * 2048
model = PPO(
    "CnnPolicy", env, n_steps=2048, batch_size=64, n_epochs=4, learning_rate=lambda f: 3e-4 * f,
    clip_range=0.2, gamma=0.99, gae_lambda=0.95, ent_coef=0.1, vf_coef=1.0, max_grad_norm=1e9,
    device="cpu", seed=0, verbose=0,
)
timer = Timer()
t0, c0 = time.perf_counter(), time.process_time()
model.learn(total_timesteps=steps, callback=timer)
total, cpu = time.perf_counter() - t0, time.process_time() - c0
print(json.dumps({
    "what": "sb3-ppo",
    "steps_per_s": steps / total,
    "rollout_s": timer.rollout_s,
    "update_s": total - timer.rollout_s,
    "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    "cpu_s": cpu,
}))
