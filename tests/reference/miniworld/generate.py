#!/usr/bin/env python3
"""Reference frames from MiniWorld itself, for tests/miniworld_reference.rs.

Renders MiniWorld's own first-person observation (80x60) for fixed poses of the agent and the
entities, and writes one PNG per pose plus poses.json. Setup (Python 3.10+, a headless EGL with
Mesa: `apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri`):

    python3 -m venv /tmp/mw && /tmp/mw/bin/pip install miniworld==2.1.0 pillow
    /tmp/mw/bin/python tests/reference/miniworld/generate.py

(2.1.0's rooms, textures, meshes, camera and lighting are identical to the 2020 release's.)
"""
import json
import math
import os
import sys

import pyglet

pyglet.options["headless"] = True  # EGL, no X server
import gymnasium as gym  # noqa: E402
import miniworld  # noqa: E402,F401
import numpy as np  # noqa: E402
from PIL import Image  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))

# (name, gym id, agent (x, z, dir), entity poses in placement order [(x, z, dir)], the agent excluded)
CASES = [
    ("oneroom_box_near", "MiniWorld-OneRoom-v0", (5.0, 5.0, 0.3), [(7.2, 4.6, 0.5)]),
    ("oneroom_box_far", "MiniWorld-OneRoom-v0", (1.0, 8.5, 0.9), [(8.5, 2.0, -1.0)]),
    ("oneroom_corner", "MiniWorld-OneRoom-v0", (8.846, 1.498, 2.6878), [(2.865, 3.323, 0.3)]),
    ("tmaze_stem", "MiniWorld-TMaze-v0", (0.0, 0.5, -0.1), [(10.0, 7.0, 0.2)]),
    ("tmaze_arm", "MiniWorld-TMaze-v0", (10.0, 1.0, -math.pi / 2), [(10.5, 6.8, 1.2)]),
    ("sidewalk_along", "MiniWorld-Sidewalk-v0", (-1.5, 0.8, -math.pi / 2 + 0.2),
     [(30.0, 30.0, -math.pi)] + [(1.0, 2.0 * i, 0.4 * i) for i in range(1, 6)] + [(-1.5, 11.0, 0.7)]),
    ("sidewalk_street", "MiniWorld-Sidewalk-v0", (-1.0, 3.0, -0.6),
     [(30.0, 30.0, -math.pi)] + [(1.0, 2.0 * i, 0.4 * i) for i in range(1, 6)] + [(-1.5, 11.0, 0.7)]),
]


def main():
    out = []
    for name, env_id, agent, poses in CASES:
        env = gym.make(env_id).unwrapped
        env.reset(seed=0)
        others = [e for e in env.entities if e is not env.agent]
        assert len(others) == len(poses), (name, len(others))
        for ent, (x, z, d) in zip(others, poses):
            ent.pos = np.array([x, 0.0, z])
            ent.dir = d
        env.agent.pos = np.array([agent[0], 0.0, agent[1]])
        env.agent.dir = agent[2]
        env._render_static()  # static meshes (the building, cones) are in the display list
        obs = env.render_obs()
        Image.fromarray(obs).save(os.path.join(HERE, f"{name}.png"))
        out.append({"name": name, "task": env_id, "agent": list(agent), "entities": [list(p) for p in poses]})
        env.close()
    with open(os.path.join(HERE, "poses.json"), "w") as f:
        json.dump({"miniworld": miniworld.__version__ if hasattr(miniworld, "__version__") else "2.1.0", "cases": out}, f, indent=1)
    print(f"wrote {len(out)} frames to {HERE}", file=sys.stderr)


if __name__ == "__main__":
    main()
