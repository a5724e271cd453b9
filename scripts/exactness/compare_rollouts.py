#!/usr/bin/env python3
"""Compares two rollouts step by step: max |difference| over qpos and qvel at chosen steps and the
first step where they differ at all.

Usage: compare_rollouts.py A B [LABEL]
A and B are either a reference JSON (scripts/exactness/gym_reference.py: {"steps": [...]}) or JSON
Lines with "qpos"/"qvel" per line (`mujoco-train replay`, scripts/exactness/mj_bare_loop.c).
Prints one line: label, steps compared, first differing step, max |Δ| at steps 1, 10, 50, 100, 150, 200.
"""
import json
import sys


def load(path):
    with open(path) as f:
        text = f.read()
    if text.lstrip().startswith('{"env"') or '"steps"' in text[:200]:
        return json.loads(text)["steps"]
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def main():
    a, b = load(sys.argv[1]), load(sys.argv[2])
    label = sys.argv[3] if len(sys.argv) > 3 else f"{sys.argv[1]} vs {sys.argv[2]}"
    n = min(len(a), len(b))
    diffs = [max(abs(x - y) for x, y in zip(p["qpos"] + p["qvel"], q["qpos"] + q["qvel"])) for p, q in zip(a[:n], b[:n])]
    first = next((k for k, d in enumerate(diffs) if d != 0), None)
    at = "  ".join(f"{k}:{diffs[k]:.1e}" if k < n else f"{k}:-" for k in (1, 10, 50, 100, 150, 200))
    print(f"{label:<58} {n - 1:>4} steps  first difference: {'none' if first is None else 'step %d' % first:<9}  max|Δ| at {at}")


if __name__ == "__main__":
    main()
