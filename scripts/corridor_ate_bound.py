#!/usr/bin/python3
"""The ATE an ideal LIO would score on a walk with a degenerate stretch.

The ideal LIO is exact everywhere except along the stretch's axis, where nothing but the IMU
holds the position: it dead-reckons the simulated accelerometer (white noise and bias random
walk, the simulator's densities) from an entry state whose bias along the axis is off by a
normal draw of the given sigma, and carries the offset it ends with to the end of the walk.
Each draw is scored like `livgo eval` (SE3 alignment, translation RMSE).

  scripts/corridor_ate_bound.py GROUNDTRUTH.tum [--start 129.5 --end 169.9 --axis 0]
      [--entry-bias 0.001 ...] [--draws 2000]

Defaults: the campus scenario's corridor (129.5-169.9 s from the start, along x).
"""
import argparse
import sys

import numpy as np

from se3_fit import se3_fit


def aligned_rmse(truth, estimate):
    rotation, translation = se3_fit(estimate, truth)
    residual = estimate @ rotation.T + translation - truth
    return np.sqrt((residual ** 2).sum(1).mean())


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("groundtruth")
    p.add_argument("--start", type=float, default=129.5, help="stretch start, s from the first pose")
    p.add_argument("--end", type=float, default=169.9, help="stretch end, s from the first pose")
    p.add_argument("--axis", type=int, default=0, help="0, 1 or 2: the stretch's axis in the truth")
    p.add_argument("--accel-noise", type=float, default=2e-3, help="m/s^2/sqrt(Hz)")
    p.add_argument("--accel-bias-walk", type=float, default=2e-4, help="m/s^3/sqrt(Hz)")
    p.add_argument("--entry-bias", type=float, nargs="+", default=[0.0, 1e-3, 2e-3, 4e-3],
                   help="one-sigma bias error along the axis at the entry, m/s^2")
    p.add_argument("--draws", type=int, default=2000)
    p.add_argument("--rate", type=float, default=20.0, help="poses per second scored")
    a = p.parse_args()
    try:
        gt = np.loadtxt(a.groundtruth, comments="#", ndmin=2)
    except OSError as e:
        sys.exit(f"{a.groundtruth}: cannot read ({e.strerror or e})")
    except ValueError as e:
        sys.exit(f"{a.groundtruth}: not a TUM trajectory ({e})")
    if gt.shape[1] < 4 or len(gt) < 10:
        sys.exit(f"{a.groundtruth}: expected TUM lines (time x y z ...), got {gt.shape}")
    t_all = gt[:, 0] - gt[0, 0]
    step = max(1, int(round(1.0 / (a.rate * np.median(np.diff(t_all))))))
    t, truth = t_all[::step], gt[::step, 1:4]
    dt = np.diff(t, prepend=t[0])
    inside = (t >= a.start) & (t <= a.end)
    if not inside.any():
        sys.exit(f"{a.groundtruth}: no poses between {a.start} and {a.end} s")
    rng = np.random.default_rng(1)
    for sigma in a.entry_bias:
        scores = np.empty(a.draws)
        for k in range(a.draws):
            # Per step: the bias walks, the white noise averages over the step.
            walk = np.where(inside, a.accel_bias_walk * np.sqrt(dt) * rng.standard_normal(len(t)), 0)
            bias = rng.normal(0.0, sigma) + np.cumsum(walk)
            white = a.accel_noise / np.sqrt(np.maximum(dt, 1e-9)) * rng.standard_normal(len(t))
            accel = np.where(inside, bias + white, 0.0)
            velocity = np.cumsum(accel * dt)
            # Out of the stretch the LiDAR holds the axis again: the offset stays, the
            # velocity error is gone.
            offset = np.cumsum(np.where(inside, velocity * dt, 0.0))
            estimate = truth.copy()
            estimate[:, a.axis] += offset
            scores[k] = aligned_rmse(truth, estimate)
        print(f"entry bias sigma {sigma * 1e3:.1f} mm/s^2: median ATE {np.median(scores):.3f} m, "
              f"90th percentile {np.percentile(scores, 90):.3f} m, "
              f"P(ATE < 0.3 m) {np.mean(scores < 0.3):.2f}  ({a.draws} draws)")


if __name__ == "__main__":
    main()
