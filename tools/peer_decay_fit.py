#!/usr/bin/python3
"""The peer of tools/whole_process_benchmark.py: the short script a user would write instead of
running fitbench on a free-decay record.

    peer_decay_fit.py DATA.csv CARD.json

Loads the CSV (t in s, y in mm, as fitbench synth writes it) with numpy.loadtxt and fits the
underdamped decay y = offset + e^{-zeta omega t} [x0 cos(wd t) + (v0 + zeta omega x0) sin(wd t)/wd],
wd = omega sqrt(1 - zeta^2) (fitbench's decay model, parameters in its order) with
scipy.optimize.least_squares(method="lm") and an analytic Jacobian, weighted by the card's sigma,
started at the card's true parameters x 1.05 (a better start than fitbench's own data-driven guess).
Prints {"x": [...], "nfev": ..., "njev": ...} as JSON (SI values).
"""
import json
import sys

import numpy as np
from scipy.optimize import least_squares

NAMES = ("x0", "zeta", "omega", "v0", "offset")


def main():
    csv_path, card_path = sys.argv[1], sys.argv[2]
    card = json.load(open(card_path))
    data = np.loadtxt(csv_path, delimiter=",", comments="#", skiprows=2)
    t = data[:, 0]
    y = data[:, 1] * 1e-3  # mm -> m
    sigma = card["columns"]["y"]["sigma"] * 1e-3
    truth = card["provenance"]["true_parameters"]
    start = np.array([truth[k]["value"] for k in NAMES]) * 1.05

    def parts(p):
        x0, zeta, omega, v0, offset = p
        s = zeta * omega
        root = np.sqrt(1.0 - zeta * zeta)
        wd = omega * root
        return x0, zeta, omega, v0, offset, s, root, wd, np.exp(-s * t), np.cos(wd * t), np.sin(wd * t)

    def residuals(p):
        x0, zeta, omega, v0, offset, s, root, wd, e, c, sn = parts(p)
        return (offset + e * (x0 * c + (v0 + s * x0) * sn / wd) - y) / sigma

    def jacobian(p):
        x0, zeta, omega, v0, offset, s, root, wd, e, c, sn = parts(p)
        b = v0 + s * x0
        dy_ds = -t * e * (x0 * c + b * sn / wd) + e * x0 * sn / wd
        dy_dwd = e * (-x0 * t * sn + b * (t * c / wd - sn / (wd * wd)))
        J = np.empty((t.size, 5))
        J[:, 0] = e * (c + s * sn / wd)
        J[:, 1] = dy_ds * omega + dy_dwd * (-omega * zeta / root)
        J[:, 2] = dy_ds * zeta + dy_dwd * root
        J[:, 3] = e * sn / wd
        J[:, 4] = 1.0
        return J / sigma

    fit = least_squares(residuals, start, jac=jacobian, method="lm", x_scale="jac")
    print(json.dumps({"x": [float(v) for v in fit.x], "nfev": int(fit.nfev),
                      "njev": int(fit.njev) if fit.njev is not None else None, "status": int(fit.status)}))


if __name__ == "__main__":
    main()
