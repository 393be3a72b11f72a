#!/usr/bin/python3
"""How well can the controller's targets be predicted at all? A ceiling for the Pearson correlation.

Fits, on Train/, an ordinary least-squares predictor of each torque target (pid_rate.*_output minus
pid_rate.*_outI, `shift` steps ahead) from the controller's 8 inputs at the current and the past
`lags` steps, and prints its Pearson correlation on Validation/. A causal network can beat a linear
model only by modelling nonlinearity; it cannot predict what the inputs do not contain (e.g. the
gyro noise in the rate-PID's D term, steps ahead).

Usage: trainer/tools/predictability.py DATA_DIR [lags=12] [train_files=2]   (needs python3-numpy)
"""
import glob
import sys

import numpy as np

data = sys.argv[1] if len(sys.argv) > 1 else "data"
lags = int(sys.argv[2]) if len(sys.argv) > 2 else 12
n_train = int(sys.argv[3]) if len(sys.argv) > 3 else 2
INPUTS = ["controller.roll", "controller.pitch", "controller.yawRate", "gyro.x", "gyro.y", "gyro.z",
          "stateEstimate.pitch", "stateEstimate.roll"]


def load(pattern, limit=None):
    out = []
    for f in sorted(glob.glob(pattern))[:limit]:
        with open(f) as fh:
            header = fh.readline().strip().split(",")
        m = np.loadtxt(f, delimiter=",", skiprows=1)
        out.append({h: m[:, k] for k, h in enumerate(header)})
    return out


def features(d, n):
    x = np.stack([d[c] for c in INPUTS], 1)
    cols = [np.ones((len(x), 1))]
    for lag in range(lags):
        z = np.zeros_like(x)
        z[lag:] = x[: len(x) - lag]
        cols.append(z)
    return np.concatenate(cols, 1)[:n]


def corr(a, b):
    a, b = a - a.mean(), b - b.mean()
    return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))


train = load(f"{data}/Train/*.csv", n_train)
val = load(f"{data}/Validation/*.csv")
for shift in (0, 6):
    rho = []
    for ax in ("roll", "pitch", "yaw"):
        def target(d):
            t = d[f"pid_rate.{ax}_output"] - d[f"pid_rate.{ax}_outI"]
            return t[shift:]
        xt = np.concatenate([features(d, len(d["gyro.x"]) - shift) for d in train])
        yt = np.concatenate([target(d) for d in train])
        w = np.linalg.lstsq(xt, yt, rcond=None)[0]
        xv = np.concatenate([features(d, len(d["gyro.x"]) - shift) for d in val])
        yv = np.concatenate([target(d) for d in val])
        rho.append(corr(xv @ w, yv))
    print(f"target shift {shift}: linear predictor from {lags} lags of the 8 inputs, validation Pearson "
          f"roll {rho[0]:.3f} pitch {rho[1]:.3f} yaw {rho[2]:.3f}")
