"""The same PUMA 560 in MuJoCo: the URDF fvsc's built-in model is generated as, loaded by
MuJoCo, driven step by step by an fvsc.control law (the paper's PD + fuzzy VSC), and the
trajectory compared with fvsc.simulate on the same scenario (mujoco_puma.png).

Both integrate the rigid body (no motor inertia or friction: MuJoCo's URDF import reads
neither) with RK4 at 0.1 ms under a 1 ms zero-order-hold controller, from one URDF text
edited where MuJoCo refuses the Toolbox's inertias (below), so what remains is the two
engines' own arithmetic: MuJoCo's inertia handling (principal axes, a mass floor for the
massless link 1) and its RK4 over its own state layout. The agreement is printed, asserted
and drawn.

    python examples/python/mujoco_puma.py [OUT_DIR]
"""
import pathlib
import sys

import matplotlib
import mujoco
import numpy as np

import fvsc
import fvsc.data
from fvsc import control, reference

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
URDF = fvsc.data.read_text("puma560.urdf")
DT, SUBSTEPS, DURATION = 1e-3, 10, 2.0

# Two inertias of the Robotics Toolbox's PUMA are not physically realisable, and MuJoCo
# rejects them (a body's principal moments must satisfy A + B >= C):
# - link 1, (0, 0.35, 0): link 1 turns only about joint 1's axis (its inertia frame's y), so
#   the other two moments never enter the dynamics; 0.35 there changes nothing;
# - link 3, (0.066, 0.086, 0.0125): 0.066 + 0.0125 < 0.086; iyy becomes 0.0785, the nearest
#   realisable value, which does change the arm (by 9 % of that one moment).
# Both simulators load this same edited URDF text.
edits = {
    '<inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.35" iyz="0.0" izz="0.0"/>':
        '<inertia ixx="0.35" ixy="0.0" ixz="0.0" iyy="0.35" iyz="0.0" izz="0.35"/>',
    '<inertia ixx="0.066" ixy="0.0" ixz="0.0" iyy="0.086" iyz="0.0" izz="0.0125"/>':
        '<inertia ixx="0.066" ixy="0.0" ixz="0.0" iyy="0.0785" iyz="0.0" izz="0.0125"/>',
}
for old, new in edits.items():
    assert URDF.count(old) == 1, old
    URDF = URDF.replace(old, new)
# MuJoCo's compiler: keep every body (no fusing of fixed links), a 1e-12 kg floor for link 1's
# zero mass (its centre of mass is on joint 1's axis, so that mass never moves); then no joint
# limits, no damping or armature, RK4.
mj_urdf = URDF.replace("<robot name=\"puma560\">", "<robot name=\"puma560\">\n  <mujoco><compiler "
                       "fusestatic=\"false\" discardvisual=\"true\" boundmass=\"1e-12\" "
                       "boundinertia=\"1e-12\" balanceinertia=\"false\"/></mujoco>")
m = mujoco.MjModel.from_xml_string(mj_urdf)
m.jnt_limited[:] = 0
m.opt.timestep = DT / SUBSTEPS
m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
m.dof_damping[:] = 0.0
m.dof_armature[:] = 0.0
d = mujoco.MjData(m)
assert m.nv == 6

robot = fvsc.Robot.from_urdf_string(URDF)                 # the same text, rigid body
# The paper's sinusoid on the three major joints, the wrist held at 0. Without the motors'
# inertia the wrist links weigh ~1e-4 kg m², so its gains are scaled down to stay stable
# under a 1 ms zero-order hold.
ref = reference.Sine([0.3, 0.3, 0.3, 0.0, 0.0, 0.0], 0.5)


def law():
    return control.PDFuzzyVSC(kp=[900, 1600, 700, 0.05, 0.05, 0.02], kv=[60, 90, 40, 0.01, 0.01, 0.004],
                              lambda_=15, gamma=[4000, 8000, 3000, 0.1, 0.1, 0.1], estimator_phi=0.5,
                              theta_bound=200)


# fvsc: one call, the loop in Rust.
res = fvsc.simulate(robot, law(), ref, DURATION, DT, substeps=SUBSTEPS)

# MuJoCo: the same law stepped from Python at every control instant, torque held between.
mj_law = law()
t = np.arange(int(round(DURATION / DT)) + 1) * DT
q_des, qd_des, qdd_des = ref.evaluate(t, 6)
d.qpos[:] = q_des[0]
d.qvel[:] = 0.0
mujoco.mj_forward(m, d)
q_mj = np.empty((len(t), 6))
for k in range(len(t)):
    q_mj[k] = d.qpos
    tau = mj_law.step(d.qpos.copy(), d.qvel.copy(), q_des[k], qd_des[k], qdd_des[k], DT)
    d.qfrc_applied[:] = tau
    for _ in range(SUBSTEPS):
        mujoco.mj_step(m, d)

diff = np.abs(q_mj - res.q).max(axis=0)
err_fvsc = res.metrics()["rms_error"]
err_mj = np.sqrt(np.mean((q_des - q_mj) ** 2, axis=0))
print("max |q_mujoco - q_fvsc| per joint (rad):", np.array2string(diff, precision=2))
print("RMS tracking error fvsc  :", np.array2string(err_fvsc, precision=5))
print("RMS tracking error MuJoCo:", np.array2string(err_mj, precision=5))
assert diff.max() < 1e-6, diff
assert np.allclose(err_fvsc, err_mj, rtol=1e-3, atol=1e-9)

fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
for j in range(3):  # the major joints, numbered from 0 (the wrist, held at 0, is not drawn)
    axes[0].plot(t, res.q[:, j], lw=1.2, label=f"fvsc, joint {j}")
    axes[0].plot(t, q_mj[:, j], "k:", lw=1)
    axes[1].semilogy(t, np.abs(q_mj[:, j] - res.q[:, j]) + 1e-17, lw=0.8, label=f"joint {j}")
axes[0].set_ylabel("q (rad); dotted: MuJoCo")
axes[0].legend(fontsize="small", loc="lower left", ncol=3)
axes[1].set_ylabel("|q_MuJoCo − q_fvsc| (rad)")
axes[1].set_xlabel("t (s)")
axes[1].legend(fontsize="small", loc="lower right", ncol=3)
shown = diff[:3].max()
fig.suptitle(f"PUMA 560, PD + fuzzy VSC: MuJoCo {mujoco.__version__} vs fvsc.simulate\n"
             f"joints 0-2 (from 0); their largest difference {shown:.1e} rad")
fig.tight_layout()
fig.savefig(OUT / "mujoco_puma.png", dpi=120)
