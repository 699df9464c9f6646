"""A UR5 from its URDF with joint errors: the probability of failure over a horizontal plane of
its workspace, as `kinrel map` computes it, plotted with matplotlib (NaN, out of reach, left
blank). Writes out/python/ur5-pf-map.png.

    pip install ./crates/kinrel-py matplotlib
    python examples/python/ur5_pf_map.py
"""
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import kinrel  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
EXAMPLES = HERE.parent

# The robot of examples/ur5-urdf.toml (the URDF, metres, degrees), every joint off by a normal
# error of σ = 0.05°, failure when the tool point is more than 1 mm from where it is told.
STUDY = """
include = "ur5-urdf.toml"

[joint_error]
all = { normal = { mean = 0, std = 0.05 } }

[limit]
error = "translation"
e_max = 0.001   # m
"""

study = kinrel.Study.from_toml(STUDY, path=EXAMPLES / "ur5-pf.toml")
robot = study.robot
print(robot, "joints:", robot.joint_names)

m = study.map("pf", "xy", [-0.9, 0.9], 0.06, offset=0.3, samples=4000, seed=1)
x, y, pf = m.axes["x"], m.axes["y"], m.values["pf"]
print(f"{m.reachable} of {m.nodes} nodes reachable; Pf from {np.nanmin(pf):.3f} to {np.nanmax(pf):.3f}")

fig, ax = plt.subplots(figsize=(6, 5))
mesh = ax.pcolormesh(x, y, pf, shading="nearest", cmap="viridis", vmin=0, vmax=1)
fig.colorbar(mesh, ax=ax, label="$p_f$ (Monte Carlo, 4000 samples a node)")
ax.set_aspect("equal")
ax.set_xlabel("x [m]")
ax.set_ylabel("y [m]")
ax.set_title("UR5 (URDF), z = 0.3 m: $P(\\|\\delta p_t\\| > 1$ mm$)$, σ = 0.05° per joint")
out = EXAMPLES.parent / "out" / "python" / "ur5-pf-map.png"
out.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(out, dpi=120, bbox_inches="tight")
print("wrote", out)
