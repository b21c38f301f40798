#!/usr/bin/python3
"""Plots of one `livgo eval suite` run: trajectory.png and error.png.

Run with Debian's /usr/bin/python3 (python3-matplotlib, python3-yaml). Exit status 3 when
matplotlib or yaml cannot be imported (the suite then skips plots with a warning), 2 for bad
arguments, 1 for unreadable inputs.

  plot_run.py --reference REF.tum --estimate EST.tum --errors errors.csv
              --scenario scenario.yaml --out-dir DIR [--modes modes.csv] [--title TEXT]

trajectory.png: top view (East/North) of the ground truth and the estimate, the estimate
coloured by its horizontal error (from errors.csv, which the suite computed by its own
association). error.png: horizontal, vertical and 3D error over scenario time with the
scenario timeline's gnss_outage, gnss_nlos, lidar_degenerate, corridor and street_canyon
intervals shaded, and the estimator's Mode A/B timeline when modes.csv is given.
"""
import argparse
import csv
import math
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import yaml
except ImportError as e:  # pragma: no cover - depends on the machine
    sys.stderr.write("plot_run.py: %s\n" % e)
    sys.exit(3)

SHADED = [
    ("gnss_outage", "tab:red", "GNSS outage"),
    ("gnss_nlos", "tab:orange", "GNSS NLOS"),
    ("lidar_degenerate", "tab:purple", "LiDAR degenerate"),
    ("corridor", "tab:gray", "corridor"),
    ("street_canyon", "tab:brown", "street canyon"),
]


def read_tum_xy(path):
    xs, ys = [], []
    with open(path) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            fields = line.split()
            xs.append(float(fields[1]))
            ys.append(float(fields[2]))
    return xs, ys


def read_tum_full(path):
    rows = []
    with open(path) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            fields = line.split()
            rows.append((float(fields[0]), float(fields[1]), float(fields[2])))
    return rows


def read_errors(path):
    t, de, dn, du = [], [], [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            t.append(float(row["t_s"]))
            de.append(float(row["dE_m"]))
            dn.append(float(row["dN_m"]))
            du.append(float(row["dU_m"]))
    return t, de, dn, du


def read_modes(path):
    modes = []
    with open(path) as f:
        for row in csv.DictReader(f):
            modes.append((float(row["start_s"]), float(row["end_s"]), row["mode"].strip()))
    return modes


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--reference", required=True)
    p.add_argument("--estimate", required=True)
    p.add_argument("--errors", required=True)
    p.add_argument("--scenario", required=True)
    p.add_argument("--out-dir", required=True)
    p.add_argument("--modes")
    p.add_argument("--title", default="")
    a = p.parse_args()

    try:
        gx, gy = read_tum_xy(a.reference)
        est = read_tum_full(a.estimate)
        t, de, dn, du = read_errors(a.errors)
        with open(a.scenario) as f:
            scenario = yaml.safe_load(f) or {}
        modes = read_modes(a.modes) if a.modes else []
    except (OSError, ValueError, KeyError, IndexError, yaml.YAMLError) as e:
        sys.stderr.write("plot_run.py: %s\n" % e)
        return 1
    timeline = scenario.get("timeline") or []
    start_gpst = float((scenario.get("truth") or {}).get("start_gpst_s", 0.0))

    horizontal = [math.hypot(e, n) for e, n in zip(de, dn)]
    vertical = [abs(u) for u in du]
    total = [math.sqrt(e * e + n * n + u * u) for e, n, u in zip(de, dn, du)]

    # Top view. Estimate poses that were matched get their error colour; the others are grey.
    err_at = {round(ti, 3): h for ti, h in zip(t, horizontal)}
    ex = [r[1] for r in est]
    ey = [r[2] for r in est]
    ec = [err_at.get(round(r[0] - start_gpst, 3), float("nan")) for r in est]
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.plot(gx, gy, color="black", linewidth=1.2, label="ground truth")
    sc = ax.scatter(ex, ey, c=ec, s=6, cmap="viridis", label="estimate", plotnonfinite=True)
    fig.colorbar(sc, ax=ax, label="horizontal error [m]")
    ax.set_xlabel("East [m]")
    ax.set_ylabel("North [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    ax.set_title((a.title + ": " if a.title else "") + "top view")
    fig.tight_layout()
    fig.savefig(a.out_dir + "/trajectory.png", dpi=110)
    plt.close(fig)

    # Error over time.
    fig, ax = plt.subplots(figsize=(10, 4.5))
    labelled = set()
    for event, colour, label in SHADED:
        for item in timeline:
            if item.get("event") != event:
                continue
            kw = {}
            if event not in labelled:
                kw["label"] = label
                labelled.add(event)
            ax.axvspan(float(item["start_s"]), float(item["end_s"]), color=colour, alpha=0.15,
                       linewidth=0, **kw)
    ax.plot(t, horizontal, linewidth=1.0, label="horizontal")
    ax.plot(t, vertical, linewidth=1.0, label="|vertical|")
    ax.plot(t, total, linewidth=1.0, color="black", alpha=0.6, label="3D")
    if modes:
        top = max(total) if total else 1.0
        y = top * 1.08
        for start, end, mode in modes:
            colour = "tab:green" if mode == "A" else "tab:red"
            ax.plot([start, end], [y, y], color=colour, linewidth=5, solid_capstyle="butt")
        ax.plot([], [], color="tab:green", linewidth=5, label="Mode A")
        ax.plot([], [], color="tab:red", linewidth=5, label="Mode B")
    ax.set_xlabel("scenario time [s]")
    ax.set_ylabel("error [m] (no alignment)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="small", ncol=2)
    ax.set_title((a.title + ": " if a.title else "") + "ENU error over time")
    fig.tight_layout()
    fig.savefig(a.out_dir + "/error.png", dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
