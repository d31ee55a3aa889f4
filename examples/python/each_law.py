"""Every control law of fvsc.control, designed in a few lines and simulated on the PUMA 560
with its wrist locked (the paper's setup: the same sinusoid on the three major joints, 40 %
band-limited noise); the tracking error of joint 1 (from 0) under each (each_law.png).

    python examples/python/each_law.py [OUT_DIR]
"""
import pathlib
import sys

import matplotlib
import numpy as np

import fvsc
from fvsc import control, disturbance, reference

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
plant = fvsc.Robot.puma560().locked({3: 0.0, 4: 0.0, 5: 0.0})   # the simulated arm
model = plant.rigid()                                            # what model-based laws know
kp, kv = [900, 1600, 700], [60, 90, 40]
laws = {
    "PD": control.PD(kp=kp, kv=kv),
    "PD + gravity": control.PDGravity(kp=kp, kv=kv, model=model),
    "computed torque": control.ComputedTorque(kp=400.0, kv=40.0, model=model),
    "sliding mode": control.SlidingMode(lambda_=15.0, k=[60, 120, 40], phi=0.05, equivalent=True, model=model),
    "fuzzy sliding mode": control.FuzzySlidingMode(lambda_=15.0, k=[60, 120, 40], phi_s=0.05, phi_ds=0.5,
                                                   equivalent=True, model=model),
    "adaptive fuzzy SM": control.AdaptiveFuzzySlidingMode(lambda_=15.0, gamma=[4000, 8000, 3000], model=model),
    "PD + fuzzy VSC (paper)": control.PDFuzzyVSC(kp=kp, kv=kv, lambda_=15.0, gamma=[4000, 8000, 3000],
                                                 estimator_phi=0.5, theta_bound=200.0),
}
ref = reference.Sine(0.3, 0.5)
fig, ax = plt.subplots(figsize=(8, 4))
for name, law in laws.items():
    res = fvsc.simulate(model, law, ref, 5.0, 1e-3, plant=plant, seed=1,
                        disturbance=disturbance.BandLimitedWhiteNoise(relative=0.4))
    rms = res.metrics()["rms_error"]
    print(f"{name:24s} RMS error {np.array2string(rms, precision=5)} rad")
    assert np.all(np.isfinite(rms)) and rms.max() < 0.2, name
    ax.plot(res.t, res.error[:, 1], lw=0.8, label=name)
ax.set_xlabel("t (s)")
ax.set_ylabel("joint 1 (0-based): q_des − q (rad)")
ax.legend(fontsize="small", ncol=2)
fig.tight_layout()
fig.savefig(OUT / "each_law.png", dpi=120)
