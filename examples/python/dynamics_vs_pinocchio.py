"""fvsc's dynamics against Pinocchio on the same URDFs: RNEA, the mass matrix (CRBA) and the
articulated-body forward dynamics on 200 random states of the PUMA 560, the UR5 and the
Panda, and the largest difference of each (a bar chart, dynamics_vs_pinocchio.png).

    python examples/python/dynamics_vs_pinocchio.py [OUT_DIR]
"""
import pathlib
import sys

import matplotlib
import numpy as np
import pinocchio as pin

import fvsc
import fvsc.data

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")


def example_robot_data() -> pathlib.Path:
    """example-robot-data's URDF folder (pip install example-robot-data)."""
    for p in sys.path:
        d = pathlib.Path(p) / "cmeel.prefix/share/example-robot-data/robots"
        if d.is_dir():
            return d
    raise SystemExit("example-robot-data is not installed (pip install example-robot-data)")


ROBOTS = example_robot_data()
URDFS = {
    "PUMA 560": fvsc.data.path("puma560.urdf"),
    "UR5": ROBOTS / "ur_description/urdf/ur5_robot.urdf",
    "Panda": ROBOTS / "panda_description/urdf/panda.urdf",
}

rng = np.random.default_rng(1)
worst = {}
for name, path in URDFS.items():
    robot = fvsc.Robot.from_urdf(path).rigid()  # the rigid body (no URDF friction), as Pinocchio's rnea
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    n = robot.dof
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (200, n)) for _ in range(3))
    tau = robot.rnea(q, qd, qdd)                # stacked: (200, n) in one call
    m = np.stack([robot.mass_matrix(x) for x in q])
    a = robot.aba(q, qd, tau)
    tau_pin = np.stack([pin.rnea(model, data, *x) for x in zip(q, qd, qdd)])
    m_pin = np.stack([pin.crba(model, data, x) for x in q])
    m_pin = np.stack([np.triu(x) + np.triu(x, 1).T for x in m_pin])
    a_pin = np.stack([pin.aba(model, data, *x) for x in zip(q, qd, tau)])
    worst[name] = {
        "RNEA τ (N m)": np.abs(tau - tau_pin).max(),
        "CRBA M (kg m²)": np.abs(m - m_pin).max(),
        "ABA q̈, relative": (np.abs(a - a_pin) / np.abs(a_pin).max(axis=1, keepdims=True)).max(),
    }
    print(name, {k: f"{v:.1e}" for k, v in worst[name].items()})
    assert all(v < 1e-9 for v in worst[name].values()), (name, worst[name])

fig, ax = plt.subplots(figsize=(7, 3.5))
keys = list(next(iter(worst.values())))
width = 0.8 / len(worst)
for k, (name, w) in enumerate(worst.items()):
    ax.bar(np.arange(len(keys)) + k * width, [max(w[key], 1e-17) for key in keys], width, label=name)
ax.set_yscale("log")
ax.set_xticks(np.arange(len(keys)) + width, keys)
ax.set_ylabel("largest |fvsc − Pinocchio|")
ax.set_title(f"fvsc vs Pinocchio {pin.__version__}, 200 random states")
ax.legend()
fig.tight_layout()
fig.savefig(OUT / "dynamics_vs_pinocchio.png", dpi=120)
