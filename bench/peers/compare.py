#!/usr/bin/env python3
"""Reads the outputs of the two peer runs of bench/peers/run.sh and prints
their table: particles, steps, wall time, particle-steps per second and the
kinetic-energy error of each, and the ratios sphmls / PySPH.

The kinetic-energy error is the same measure for both codes:

    err(t) = (Ek(t) / Ek(0)) / exp(-16 pi^2 t / Re) - 1

on each code's own samples in [0, t_end] (PySPH: its output files, every
100 steps; sphmls: its time series, every 0.02), at t = t_end and as the
largest |err| over the samples. The exact decay is the one of the 2D
Taylor-Green vortex with wavenumber 2 pi on the unit square, U = 1, which
both codes run (PySPH's example: L = 1, u = -U cos 2 pi x sin 2 pi y e^{bt},
b = -8 pi^2 / Re, so Ek ~ e^{2bt}). PySPH's own measure, Ek / ke_ex - 1 with
its ke_ex from results.npz (the exact velocity at the particles' current
positions), is printed below the table.

Only the standard library and numpy (for PySPH's results.npz) are needed.
"""

import argparse
import csv
import math
import os
import re
import sys


def exact_energy(t, reynolds):
    return math.exp(-16.0 * math.pi ** 2 * t / reynolds)


def errors(times, energies, reynolds):
    """(t, err) per sample, energies normalised by the first sample's."""
    e0 = energies[0]
    return [(t, e / e0 / exact_energy(t, reynolds) - 1.0) for t, e in zip(times, energies)]


def pysph(outdir, reynolds):
    """PySPH's run: particles, steps, its own loop time, the Ek errors."""
    import numpy as np

    res = np.load(os.path.join(outdir, "results.npz"))
    t, ke, ke_ex = (np.asarray(res[k], dtype=float) for k in ("t", "ke", "ke_ex"))
    log = open(os.path.join(outdir, "taylor_green.log")).read()
    iterations = [int(m) for m in re.findall(r"Writing output at time \S+, iteration (\d+)", log)]
    loop = re.findall(r"Run took: ([0-9.eE+-]+) secs", log)
    if not iterations or not loop:
        sys.exit(f"compare.py: no iteration count or 'Run took' in {outdir}/taylor_green.log")
    # The particles of the last output file (real particles, no ghosts).
    outputs = sorted(f for f in os.listdir(outdir) if re.fullmatch(r"taylor_green_\d+\.(npz|hdf5)", f))
    last = os.path.join(outdir, outputs[-1])
    from pysph.solver.utils import load

    particles = load(last)["arrays"]["fluid"].get_number_of_particles()
    own = ke / ke_ex - 1.0
    return {
        "particles": particles,
        "steps": max(iterations),
        "loop_s": float(loop[-1]),
        "errors": errors(list(t), list(ke), reynolds),
        "own_end": float(own[-1]),
        "own_max": float(np.abs(own).max()),
        "t_end": float(t[-1]),
    }


def sphmls(outdir, reynolds):
    """Our run: the single series of tgv-2d's fig13-kinetic-energy.csv and
    the steps and loop time of its errors.csv."""
    case = os.path.join(outdir, "tgv-2d")
    series = {}
    with open(os.path.join(case, "fig13-kinetic-energy.csv"), newline="") as f:
        for row in csv.DictReader(f):
            series.setdefault(row["series"], []).append((float(row["x"]), float(row["y"])))
    runs = [k for k in series if k != "exact"]
    if len(runs) != 1:
        sys.exit(f"compare.py: expected one run in {case}/fig13-kinetic-energy.csv, found {runs}")
    label = runs[0]
    points = series[label]
    with open(os.path.join(case, "errors.csv"), newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["run"] == label]
    if len(rows) != 1:
        sys.exit(f"compare.py: expected one row of {label!r} in {case}/errors.csv")
    row = rows[0]
    if row.get("stopped", "no") != "no":
        print(f"warning: the sphmls run stopped early: {row['stopped']}", file=sys.stderr)
    return {
        "label": label,
        "particles": int(row["N"]) ** 2,
        "steps": int(row["steps"]),
        "loop_s": float(row["wall s"]),
        "errors": errors([p[0] for p in points], [p[1] for p in points], reynolds),
        "t_end": points[-1][0],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pysph", required=True, help="PySPH's output folder (-d of the example)")
    ap.add_argument("--sphmls", required=True, help="the --out folder of verify")
    ap.add_argument("--pysph-wall", type=float, required=True, help="wall seconds of PySPH's invocation")
    ap.add_argument("--sphmls-wall", type=float, required=True, help="wall seconds of verify's invocation")
    ap.add_argument("--re", type=float, default=100.0)
    a = ap.parse_args()

    p = pysph(a.pysph, a.re)
    s = sphmls(a.sphmls, a.re)
    p["wall_s"], s["wall_s"] = a.pysph_wall, a.sphmls_wall
    for r in (p, s):
        r["end"] = r["errors"][-1][1]
        r["max"] = max(abs(e) for _, e in r["errors"])
        r["rate"] = r["particles"] * r["steps"] / r["wall_s"]
        r["loop_rate"] = r["particles"] * r["steps"] / r["loop_s"]

    head = ["code", "scheme", "particles", "steps", "wall s", "loop s",
            "particle-steps/s", "Ek error t=end (%)", "max abs Ek error (%)"]
    rows = [
        ["PySPH", "EDAC (taylor_green example)", p],
        ["sphmls", s["label"], s],
    ]
    table = [head]
    for code, scheme, r in rows:
        table.append([code, scheme, str(r["particles"]), str(r["steps"]), f"{r['wall_s']:.1f}",
                      f"{r['loop_s']:.1f}", f"{r['rate']:.3g}", f"{100 * r['end']:+.2f}",
                      f"{100 * r['max']:.2f}"])
    widths = [max(len(row[i]) for row in table) for i in range(len(head))]
    for k, row in enumerate(table):
        print("| " + " | ".join(c.ljust(w) if i < 2 else c.rjust(w)
                               for i, (c, w) in enumerate(zip(row, widths))) + " |")
        if k == 0:
            print("|" + "|".join("-" * (w + 1) + ("-" if i < 2 else ":") for i, w in enumerate(widths)) + "|")
    print()
    print(f"t_end: PySPH {p['t_end']:g}, sphmls {s['t_end']:g}; samples: PySPH {len(p['errors'])}, "
          f"sphmls {len(s['errors'])}")
    print(f"ratios sphmls / PySPH: wall time {s['wall_s'] / p['wall_s']:.3f} "
          f"(time to solution; < 1: sphmls faster), "
          f"particle-steps/s {s['rate'] / p['rate']:.3f}, loop particle-steps/s "
          f"{s['loop_rate'] / p['loop_rate']:.3f}, "
          f"|Ek error| at t_end {abs(s['end']) / abs(p['end']):.3f}, "
          f"max |Ek error| {s['max'] / p['max']:.3f}")
    print(f"PySPH's own measure (Ek / ke_ex - 1, results.npz): {100 * p['own_end']:+.2f} % at t_end, "
          f"max |.| {100 * p['own_max']:.2f} %")
    faster = s["wall_s"] < p["wall_s"]
    no_larger = abs(s["end"]) <= abs(p["end"]) and s["max"] <= p["max"]
    print(f"verdict: sphmls {'faster' if faster else 'NOT faster'} than PySPH EDAC in wall time, "
          f"Ek error {'no larger' if no_larger else 'LARGER'} (at t_end and max)")


if __name__ == "__main__":
    main()
