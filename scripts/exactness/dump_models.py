#!/usr/bin/env python3
"""Dumps every physics-relevant array of a compiled MuJoCo model, at full precision, as JSON.

The reference for tests/model_identity.rs: Gymnasium 1.4.0's own asset files compiled by the
`mujoco` 2.2.2 wheel (the engine version Debian ships). Set-up (Python 3.10; MuJoCo 2.2.2 has no
wheel for newer Pythons):
    python3.10 -m venv gymref && gymref/bin/pip install mujoco==2.2.2 gymnasium==1.4.0 imageio packaging
Run (writes tests/reference/models/<name>.json):
    gymref/bin/python scripts/exactness/dump_models.py [OUT_DIR=tests/reference/models] [MODEL.xml ...]
Without MODEL arguments it dumps Gymnasium's ant, half_cheetah, hopper, humanoid and walker2d.

What is dumped (names as in mjmodel.h; the Rust side, src/mujoco/arrays.rs, lists the same):
- sizes that shape the physics (nq, nv, nu, ..., njmax, nconmax, nstack, nuser_*),
- every mjModel array of the body, jnt, dof, geom, site, actuator, tendon, wrap, pair, exclude,
  eq and sensor groups, and qpos0 / qpos_spring, except the purely visual ones (rgba, matid,
  tendon_width),
- every field of `opt` (mjOption) as `opt.<field>` and of `stat` (mjStatistic: meaninertia scales
  the solver's tolerances) as `stat.<field>`,
- object names per kind (body, joint, geom, actuator).
Floats are written with Python's repr (shortest round-trip text), so parsing gives the same
double bit for bit. Shapes are [rows, cols] of the C array.
"""
import json
import sys
from pathlib import Path

import mujoco
import numpy as np

SIZES = ["nq", "nv", "nu", "na", "nbody", "njnt", "ngeom", "nsite", "npair", "nexclude", "neq", "ntendon",
         "nwrap", "nsensor", "nmocap", "nM", "nD", "nemax", "njmax", "nconmax", "nstack", "nuserdata",
         "nsensordata", "nuser_body", "nuser_jnt", "nuser_geom", "nuser_site", "nuser_tendon",
         "nuser_actuator", "nuser_sensor"]
GROUPS = ("body_", "jnt_", "dof_", "geom_", "site_", "actuator_", "tendon_", "wrap_", "pair_", "exclude_",
          "eq_", "sensor_")
VISUAL = {"geom_rgba", "site_rgba", "tendon_rgba", "geom_matid", "site_matid", "tendon_matid", "tendon_width"}
NAMED = {"body": mujoco.mjtObj.mjOBJ_BODY, "joint": mujoco.mjtObj.mjOBJ_JOINT,
         "geom": mujoco.mjtObj.mjOBJ_GEOM, "actuator": mujoco.mjtObj.mjOBJ_ACTUATOR}
COUNT = {"body": "nbody", "joint": "njnt", "geom": "ngeom", "actuator": "nu"}
DTYPE = {np.dtype("float64"): "f8", np.dtype("int32"): "i4", np.dtype("uint8"): "u1"}


def entry(values):
    a = np.asarray(values)
    if a.ndim == 0:
        a = a.reshape(1)
    rows, cols = (a.shape[0], 1) if a.ndim == 1 else a.shape
    kind = DTYPE[a.dtype]
    flat = a.reshape(-1)
    vals = [float(x) for x in flat] if kind == "f8" else [int(x) for x in flat]
    return {"dtype": kind, "shape": [int(rows), int(cols)], "values": vals}


def dump(path):
    m = mujoco.MjModel.from_xml_path(str(path))
    arrays = {}
    for n in SIZES:
        arrays[n] = entry(np.int32(getattr(m, n)))
    for n in ("qpos0", "qpos_spring"):
        arrays[n] = entry(getattr(m, n))
    for n in sorted(dir(m)):
        if n.startswith(GROUPS) and n not in VISUAL and isinstance(getattr(m, n), np.ndarray):
            arrays[n] = entry(getattr(m, n))
    for obj, prefix in ((m.opt, "opt"), (m.stat, "stat")):
        for f in sorted(x for x in dir(obj) if not x.startswith("_")):
            v = getattr(obj, f)
            if isinstance(v, (int, float, np.ndarray)):
                arrays[f"{prefix}.{f}"] = entry(np.int32(v) if isinstance(v, int) else np.float64(v) if isinstance(v, float) else v)
    names = {kind: [mujoco.mj_id2name(m, t, i) or "" for i in range(getattr(m, COUNT[kind]))] for kind, t in NAMED.items()}
    return {"source": str(path), "mujoco": mujoco.__version__, "arrays": arrays, "names": names}


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("tests/reference/models")
    files = [Path(p) for p in sys.argv[2:]]
    if not files:
        import gymnasium
        assets = Path(gymnasium.__file__).parent / "envs" / "mujoco" / "assets"
        files = [assets / f"{n}.xml" for n in ("ant", "half_cheetah", "hopper", "humanoid", "walker2d")]
        print(f"gymnasium {gymnasium.__version__}, mujoco {mujoco.__version__}")
    out.mkdir(parents=True, exist_ok=True)
    for f in files:
        d = dump(f)
        if "site-packages" in d["source"]:
            d["source"] = "gymnasium/envs/mujoco/assets/" + f.name
        (out / f"{f.stem}.json").write_text(json.dumps(d, indent=None, separators=(",", ":")) + "\n")
        print(f"{f} -> {out / (f.stem + '.json')}: {len(d['arrays'])} arrays")


if __name__ == "__main__":
    main()
