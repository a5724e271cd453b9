#!/usr/bin/env python3
"""Stable-Baselines3 PPO on the same task, one thread, for `mujoco-train bench train`: prints one
JSON line {"what": "sb3-ppo", "steps_per_s", "rollout_s", "update_s", "peak_rss_mib"}.

Settings as the harness's PPO: 2048 steps per iteration, 10 epochs of minibatches of 64, two
64x64 tanh trunks, lr 3e-4 (Humanoid 1e-4), clip 0.2 (Humanoid 0.1), gamma 0.99, lambda 0.95,
vf_coef 1, no entropy bonus, no gradient clipping, running observation normalisation (clip 5).
Usage: PYTHON sb3_ppo_bench.py TASK ITERATIONS   (exit code 3: SB3 or its dependencies missing)
Set-up: python3.10 -m venv sb3 && sb3/bin/pip install mujoco==2.2.2 stable-baselines3 imageio packaging
Self-contained on purpose: `mujoco-train bench` embeds this file and runs it with `python -c`,
so it repeats the rollout-timing callback of its sibling script rather than importing it.
"""
import json
import warnings
import resource
import sys
import time

warnings.filterwarnings("ignore")

try:
    import torch
    import gymnasium as gym
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
except ImportError as e:  # the caller prints this and skips the column
    print(f"missing: {e}", file=sys.stderr)
    sys.exit(3)

ENVS = {"hopper": "Hopper-v4", "halfcheetah": "HalfCheetah-v4", "walker2d": "Walker2d-v4", "ant": "Ant-v4", "humanoid": "Humanoid-v4"}
task, iterations = sys.argv[1], int(sys.argv[2])
if task not in ENVS:
    print(f"no Gymnasium task for {task!r} (known: {', '.join(ENVS)})", file=sys.stderr)
    sys.exit(2)
torch.set_num_threads(1)
humanoid = task == "humanoid"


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


env = VecNormalize(DummyVecEnv([lambda: gym.make(ENVS[task])]), norm_obs=True, norm_reward=False, clip_obs=5.0)
model = PPO(
    "MlpPolicy", env, n_steps=2048, batch_size=64, n_epochs=10, learning_rate=1e-4 if humanoid else 3e-4,
    clip_range=0.1 if humanoid else 0.2, gamma=0.99, gae_lambda=0.95, ent_coef=0.0, vf_coef=1.0,
    max_grad_norm=1e9, policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=torch.nn.Tanh),
    device="cpu", seed=0, verbose=0,
)
timer = Timer()
steps = iterations * 2048
t0 = time.perf_counter()
model.learn(total_timesteps=steps, callback=timer)
total = time.perf_counter() - t0
print(json.dumps({
    "what": "sb3-ppo",
    "steps_per_s": steps / total,
    "rollout_s": timer.rollout_s,
    "update_s": total - timer.rollout_s,
    "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
}))
