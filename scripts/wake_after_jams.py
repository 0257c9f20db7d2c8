#!/usr/bin/env python3
"""Issue 8, finding F14: do backward bursts follow the end of jams, as the paper says?

    python3 scripts/wake_after_jams.py RUNDIR [--t0 S] [--after T0S]

Reads RUNDIR/wake.csv, RUNDIR/wake_detail.csv and RUNDIR/analysis/jams.csv (spreadlab run +
analyze) and prints, over the analysed time window of the jams:
  - the distribution of the net wake momentum p_x and of its backward part (clumps with u_x < 0),
  - the fastest backward clump (u_x / U) and how often one moves back faster than U,
  - the lowest backward part within AFTER t0 after each jam end, against the same statistic
    after as many times drawn uniformly over the window (a seeded draw), so that a burst that
    follows arch collapse shows as a lower value after the jam ends than after random times.
Only the Python standard library; a tool for the investigation prose of docs/validation.md.
"""
import argparse
import csv
import json
import random
import statistics


def read(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def lowest_after(t, y, start, length):
    vals = [v for tt, v in zip(t, y) if start <= tt <= start + length]
    return min(vals) if vals else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("rundir")
    ap.add_argument("--after", type=float, default=1.0, help="window after a jam end, in t0 (default 1)")
    a = ap.parse_args()
    summary = json.load(open(a.rundir + "/summary.json"))
    t0 = summary["t0"]
    wake = read(a.rundir + "/wake.csv")
    det = read(a.rundir + "/wake_detail.csv")
    jams = read(a.rundir + "/analysis/jams.csv")
    t = [r["t"] for r in det]
    back = [r["px_back"] for r in det]
    if jams:
        lo = min(j["t_start"] for j in jams)
        hi = max(j["t_start"] + j["duration_s"] for j in jams)
    else:
        lo, hi = t[0], t[-1]
    inside = [i for i, tt in enumerate(t) if lo <= tt <= hi]
    px = [wake[i]["px"] for i in inside]
    pb = [back[i] for i in inside]
    um = [det[i]["ux_min_over_U"] for i in inside]
    n = [det[i]["clumps"] for i in inside]
    q = lambda v, p: sorted(v)[min(len(v) - 1, int(p * len(v)))]
    print(f"window {lo / t0:.1f}-{hi / t0:.1f} t0, {len(inside)} samples, {statistics.mean(n):.1f} clumps in the wake region")
    print(f"p_x: mean {statistics.mean(px):.3f}, 1 % {q(px, 0.01):.3f}, min {min(px):.3f}, max {max(px):.3f}")
    print(f"backward part: mean {statistics.mean(pb):.3f}, 1 % {q(pb, 0.01):.3f}, min {min(pb):.3f}")
    print(f"fastest backward clump: u_x/U = {min(um):.3f}; samples with a clump back faster than U: "
          f"{sum(u < -1 for u in um) / len(um):.4f}")
    ends = [j["t_start"] + j["duration_s"] for j in jams if not j.get("censored", 0)]
    long_ends = [j["t_start"] + j["duration_s"] for j in jams if j["duration_over_t0"] >= 0.2 and not j.get("censored", 0)]
    rng = random.Random(1)
    for name, times in (("all jams", ends), ("jams >= 0.2 t0", long_ends)):
        after = [v for v in (lowest_after(t, back, e, a.after * t0) for e in times) if v is not None]
        rand = [v for v in (lowest_after(t, back, rng.uniform(lo, hi), a.after * t0) for _ in times) if v is not None]
        if not after:
            print(f"{name}: none")
            continue
        print(f"{name}: {len(after)} ends; lowest backward part within {a.after:g} t0 after an end: median "
              f"{statistics.median(after):.3f}, mean {statistics.mean(after):.3f}; after random times: median "
              f"{statistics.median(rand):.3f}, mean {statistics.mean(rand):.3f}")


if __name__ == "__main__":
    main()
