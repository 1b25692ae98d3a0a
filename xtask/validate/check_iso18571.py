"""Rate the curves of an `occupant validate nbdl15` run with objective-rating-metrics
(TU Graz/OpenVT's ISO/TS 18571) and recompute the corridor with numpy, as the second
route the Rust implementation is tested against.

    python check_iso18571.py OUT_DIR > ratings.json

Reads OUT_DIR/curves/<channel>.csv (t_ms, corridor_mean/lower/upper, subject_<ID>,
<occupant>_<ID>, on a 0.5 ms grid), resamples each model run and its subject at the
standard's 10 kHz on 0-200 ms (linear interpolation, as the Rust side does) and
prints, per channel and run, the package's corridor, phase, magnitude, slope and
overall ratings, and the largest difference between the file's corridor and numpy's
mean and mean ± sample SD of the subjects.
"""

import json
import sys

import numpy as np
from objective_rating_metrics.rating import ISO18571

CHANNELS = ["head_ax", "head_az", "head_rotation", "head_alpha"]


def main(out_dir):
    result = {}
    for ch in CHANNELS:
        path = f"{out_dir}/curves/{ch}.csv"
        names = open(path).readline().strip().split(",")
        data = np.loadtxt(path, delimiter=",", skiprows=1)
        col = {n: data[:, i] for i, n in enumerate(names)}
        t = col["t_ms"] * 1e-3
        grid = np.round(np.arange(0, 2001) * 1e-4, 10)
        subjects = [n for n in names if n.startswith("subject_")]
        stack = np.array([col[s] for s in subjects])
        mean = stack.mean(axis=0)
        sd = stack.std(axis=0, ddof=1)
        corridor = max(
            np.abs(mean - col["corridor_mean"]).max(),
            np.abs(mean - sd - col["corridor_lower"]).max(),
            np.abs(mean + sd - col["corridor_upper"]).max(),
        )
        runs = {}
        for n in names:
            if n == "t_ms" or n.startswith("subject_") or n.startswith("corridor_"):
                continue
            sid = n.rsplit("_", 1)[1]
            ref = np.vstack((grid, np.interp(grid, t, col[f"subject_{sid}"]))).T
            cmp = np.vstack((grid, np.interp(grid, t, col[n]))).T
            r = ISO18571(reference_curve=ref, comparison_curve=cmp)
            runs[n] = {
                "Z": r.corridor_rating(ndigits=-1),
                "E_P": r.phase_rating(ndigits=-1),
                "E_M": r.magnitude_rating(ndigits=-1),
                "E_S": r.slope_rating(ndigits=-1),
                "R": r.overall_rating(ndigits=-1),
            }
        result[ch] = {"corridor_max_difference": float(corridor), "runs": runs}
    json.dump(result, sys.stdout, indent=1)


if __name__ == "__main__":
    main(sys.argv[1])
