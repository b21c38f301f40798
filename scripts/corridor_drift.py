#!/usr/bin/python3
"""Splits a campus LIO run's drift along the corridor into what its entry state explains and
what the corridor's updates added.

    scripts/corridor_drift.py RUNS LOGS [-f FIRST] [-n SEEDS] [--entry 131] [--exit 167]

RUNS is a `scripts/lio_seeds.sh` run folder (RUNS/seed_k/{trajectory_local.tum,frames.csv}),
LOGS its logs folder (LOGS/campus_seed_k/{groundtruth.tum,truth_imu_bias.csv,scenario.yaml}).
Per seed, at --entry (scenario seconds; the corridor starts at 129.5 s and the degeneracy
measure's window is full a second later) it takes the filter's velocity error and
acceleration error along the corridor's axis (G to ENU by an SE3 fit over the first 128 s;
the acceleration error is the tilt, accelerometer-bias and gravity errors together, as the
model's R(f - b) + g sees them) and prints:
  - the drift a dead reckoning from that entry state would make by --exit,
    v t + a t^2 / 2 (t = exit - entry), and
  - the drift the run made (the axis error at --exit minus that at --entry).
Their difference is what the corridor itself added: the LiDAR's updates (its axis
information is plane-fit noise there) and the bias walk. Needs the frames.csv columns
velocity_*, accel_bias_* and gravity_*.

    scripts/corridor_drift.py RUNS LOGS -f 4 -n 1 --frames 130 136 [--kick 0.004]

prints every frame instead: its weakest position information (lambda_min_position) and the
velocity and position errors along the axis, marking the frames that moved the velocity error
by more than --kick m/s (the corridor's single frames above the weak-direction floor).

    scripts/corridor_drift.py RUNS LOGS -n 27 --exit-velocity [--from 128.3] [--to 166.6]

asks how much of the drift the velocity error at the corridor's end explains: per seed, the
drift along the axis from --from (the last frame the LiDAR holds the axis) to --to (the last
frame before the exit's scans correct the velocity) against (v_from + v_to) t / 2, the drift of
a constant acceleration error with those end velocities. What is left is what a smoother that
knows the velocity after the corridor could not recover.
"""
import argparse
import csv
import sys

import numpy as np
from scipy.spatial.transform import Rotation

from se3_fit import se3_fit


def fail(message):
    print(f"corridor_drift.py: {message}", file=sys.stderr)
    sys.exit(1)


def load(path, **kw):
    try:
        return np.loadtxt(path, ndmin=2, **kw)
    except (OSError, ValueError) as e:
        fail(f"{path}: cannot read ({e})")


def gnss_time_offset(scenario_yaml):
    try:
        in_truth = False
        for line in open(scenario_yaml):
            if line.startswith("truth:"):
                in_truth = True
            elif in_truth and "gnss_time_offset_s:" in line:
                return float(line.split(":")[1])
    except OSError as e:
        fail(f"{scenario_yaml}: cannot read ({e})")
    return 0.0


def load_run(run, log):
    """The run's estimate, its frames and the truth, with G aligned to ENU by an SE3 fit over
    the first 128 s."""
    gt = load(f"{log}/groundtruth.tum")
    offset = gnss_time_offset(f"{log}/scenario.yaml")
    est = load(f"{run}/trajectory_local.tum")
    est[:, 0] += offset
    t0 = gt[0, 0]
    first = est[:, 0] < t0 + 128.0
    if first.sum() < 10:
        fail(f"{run}/trajectory_local.tum: fewer than 10 poses in the first 128 s")
    truth_first = np.stack([np.interp(est[first, 0], gt[:, 0], gt[:, i]) for i in (1, 2, 3)], 1)
    R_align, t_align = se3_fit(est[first, 1:4], truth_first)
    try:
        rows = [r for r in csv.DictReader(open(f"{run}/frames.csv")) if r["status"] == "ok"]
        times = np.array([float(r["t_gpst_s"]) + offset for r in rows])
    except (OSError, KeyError, ValueError) as e:
        fail(f"{run}/frames.csv: cannot read ({e})")
    if not rows:
        fail(f"{run}/frames.csv: no frame with status ok")
    return dict(gt=gt, tg=gt[:, 0], t0=t0, offset=offset, est=est, R_align=R_align,
                t_align=t_align, rows=rows, times=times,
                v_truth=np.gradient(gt[:, 1:4], gt[:, 0], axis=0))


def frame_kicks(run, log, first, last, axis, kick):
    """Per frame from FIRST to LAST (scenario seconds): the weakest position information and the
    velocity and position errors along the axis; a frame whose velocity error moved by more
    than KICK m/s is marked."""
    d = load_run(run, log)
    est, gt, tg = d["est"], d["gt"], d["tg"]
    previous = None
    for r, t in zip(d["rows"], d["times"]):
        if not d["t0"] + first <= t <= d["t0"] + last:
            continue
        i, j = int(np.argmin(abs(est[:, 0] - t))), int(np.argmin(abs(tg - t)))
        try:
            v = np.array([float(r["velocity_" + k]) for k in "xyz"])
            information = float(r["lambda_min_position"])
        except (KeyError, ValueError) as e:
            fail(f"{run}/frames.csv: missing velocity or lambda_min_position columns ({e})")
        v_error = (d["R_align"] @ v - d["v_truth"][j])[axis]
        p_error = (d["R_align"] @ est[i, 1:4] + d["t_align"] - gt[j, 1:4])[axis]
        moved = 0.0 if previous is None else v_error - previous
        previous = v_error
        mark = "  <- kick" if abs(moved) > kick else ""
        print(f"{t - d['t0']:7.1f} s  lambda_min {information:9.0f} m^-2  velocity error "
              f"{v_error:+.3f} m/s (moved {moved:+.4f})  position error {p_error:+.3f} m{mark}")


def exit_velocity_figures(run, log, first, last, axis):
    """The axis drift from FIRST to LAST (scenario seconds) and the velocity errors there."""
    d = load_run(run, log)
    est, gt, tg, t0 = d["est"], d["gt"], d["tg"], d["t0"]

    def at(rel):
        k = int(np.argmin(abs(d["times"] - (t0 + rel))))
        t, r = d["times"][k], d["rows"][k]
        i, j = int(np.argmin(abs(est[:, 0] - t))), int(np.argmin(abs(tg - t)))
        try:
            v = np.array([float(r["velocity_" + c]) for c in "xyz"])
        except (KeyError, ValueError) as e:
            fail(f"{run}/frames.csv: missing velocity columns ({e})")
        p_error = (d["R_align"] @ est[i, 1:4] + d["t_align"] - gt[j, 1:4])[axis]
        return p_error, (d["R_align"] @ v - d["v_truth"][j])[axis]

    p0, v0 = at(first)
    p1, v1 = at(last)
    return p1 - p0, v0, v1, 0.5 * (v0 + v1) * (last - first)


def seed_figures(run, log, entry, exit_, axis):
    d = load_run(run, log)
    gt, tg, t0, est = d["gt"], d["tg"], d["t0"], d["est"]
    R_align, t_align, rows, times = d["R_align"], d["t_align"], d["rows"], d["times"]
    v_truth = d["v_truth"]
    offset = d["offset"]
    bias_truth = load(f"{log}/truth_imu_bias.csv", delimiter=",", skiprows=1)

    def state_at(rel):
        t_want = t0 + rel
        r = rows[int(np.argmin(abs(times - t_want)))]
        t = float(r["t_gpst_s"]) + offset
        i, j = int(np.argmin(abs(est[:, 0] - t))), int(np.argmin(abs(tg - t)))
        try:
            v = np.array([float(r["velocity_" + k]) for k in "xyz"])
            b = np.array([float(r["accel_bias_" + k]) for k in "xyz"])
            g = np.array([float(r["gravity_" + k]) for k in "xyz"])
        except (KeyError, ValueError) as e:
            fail(f"{run}/frames.csv: missing velocity/bias/gravity columns ({e})")
        R_est = Rotation.from_quat(est[i, 4:8]).as_matrix()
        R_true = Rotation.from_quat(gt[j, 4:8]).as_matrix()
        tilt = np.cross(Rotation.from_matrix(R_align @ R_est @ R_true.T).as_rotvec(),
                        [0.0, 0.0, np.linalg.norm(g)])
        b_true = bias_truth[int(np.argmin(abs(bias_truth[:, 0] - t))), 4:7]
        accel_error = tilt + R_align @ R_est @ (b_true - b) + (R_align @ g -
                                                               [0, 0, -np.linalg.norm(g)])
        position_error = R_align @ est[i, 1:4] + t_align - gt[j, 1:4]
        return position_error[axis], (R_align @ v - v_truth[j])[axis], accel_error[axis]

    p0, v0, a0 = state_at(entry)
    p1, _, _ = state_at(exit_)
    t = exit_ - entry
    return v0, a0, v0 * t + 0.5 * a0 * t * t, p1 - p0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs")
    ap.add_argument("logs")
    ap.add_argument("-f", "--first", type=int, default=1)
    ap.add_argument("-n", "--seeds", type=int, default=9)
    ap.add_argument("--entry", type=float, default=131.0)
    ap.add_argument("--exit", type=float, default=167.0)
    ap.add_argument("--axis", type=int, default=0, help="ENU axis of the corridor (0: east)")
    ap.add_argument("--frames", type=float, nargs=2, metavar=("FIRST_S", "LAST_S"),
                    help="print every frame between these scenario seconds instead")
    ap.add_argument("--kick", type=float, default=0.004,
                    help="with --frames, mark a velocity error that moved more than this, m/s")
    ap.add_argument("--exit-velocity", action="store_true",
                    help="the drift against what the end velocities explain (see above)")
    ap.add_argument("--from", dest="from_s", type=float, default=128.3)
    ap.add_argument("--to", dest="to_s", type=float, default=166.6)
    a = ap.parse_args()
    if a.exit_velocity:
        if a.seeds < 1 or a.first < 1 or a.to_s <= a.from_s:
            fail("want -f, -n >= 1 and --to after --from")
        drifts, left = [], []
        for k in range(a.first, a.first + a.seeds):
            drift, v0, v1, explained = exit_velocity_figures(
                f"{a.runs}/seed_{k}", f"{a.logs}/campus_seed_{k}", a.from_s, a.to_s, a.axis)
            drifts.append(abs(drift))
            left.append(abs(drift - explained))
            print(f"seed {k:2d}: drift {drift:+6.2f} m, velocity error {v0:+.3f} -> {v1:+.3f} m/s, "
                  f"explained {explained:+6.2f} m, left {drift - explained:+6.2f} m")
        drifts, left = np.array(drifts), np.array(left)
        print(f"seeds {a.first}-{a.first + a.seeds - 1}: drift median |.| {np.median(drifts):.2f} m "
              f"(rms {np.sqrt((drifts ** 2).mean()):.2f}); left median |.| {np.median(left):.2f} m "
              f"(rms {np.sqrt((left ** 2).mean()):.2f})")
        return
    if a.frames:
        if a.frames[1] <= a.frames[0]:
            fail("--frames wants FIRST_S before LAST_S")
        for k in range(a.first, a.first + a.seeds):
            print(f"seed {k}:")
            frame_kicks(f"{a.runs}/seed_{k}", f"{a.logs}/campus_seed_{k}", a.frames[0],
                        a.frames[1], a.axis, a.kick)
        return
    if a.seeds < 1 or a.first < 1 or a.exit <= a.entry:
        fail("want -f, -n >= 1 and --exit after --entry")
    added, entry_accel = [], []
    for k in range(a.first, a.first + a.seeds):
        v, acc, dr, actual = seed_figures(f"{a.runs}/seed_{k}", f"{a.logs}/campus_seed_{k}",
                                          a.entry, a.exit, a.axis)
        added.append(actual - dr)
        entry_accel.append(abs(acc))
        print(f"seed {k:2d}: entry velocity error {v:+.3f} m/s, acceleration error "
              f"{acc * 1e3:+5.1f} mm/s^2 -> dead reckoning {dr:+6.2f} m; run {actual:+6.2f} m; "
              f"corridor added {actual - dr:+6.2f} m")
    added = np.abs(np.array(added))
    rms = np.sqrt((added ** 2).mean())
    print(f"seeds {a.first}-{a.first + a.seeds - 1}: entry acceleration error median |.| "
          f"{np.median(entry_accel) * 1e3:.1f} mm/s^2; corridor added median |.| "
          f"{np.median(added):.2f} m, max {added.max():.2f} m, rms {rms:.2f} m")


if __name__ == "__main__":
    main()
