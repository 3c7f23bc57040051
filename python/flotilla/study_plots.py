"""Plots of a finished study (`flotilla sweep`), from DIR/results.csv and DIR/study.json:

- a 1-D grid: each metric against the parameter, the median over the samples with the 10-90 %
  band (DIR/plots/<metric>.png);
- a 2-D grid: a heat map of each metric's median (DIR/plots/<metric>.png);
- random parameters (Monte-Carlo): a histogram of each metric (DIR/plots/<metric>_histogram.png)
  and the convergence rate (DIR/plots/convergence.png), per grid point when there is a grid.

    python3 build/python/flotilla/study_plots.py DIR

Each file is written under a temporary name and renamed: no partial files.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def _save(figure, path):
    temporary = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".tmp.png")
    figure.tight_layout()
    figure.savefig(temporary, dpi=100)
    plt.close(figure)
    os.replace(temporary, path)
    return path


def _quantiles(values):
    values = sorted(v for v in values if not math.isnan(v))
    if not values:
        return math.nan, math.nan, math.nan

    def q(p):
        x = p * (len(values) - 1)
        lo = int(math.floor(x))
        hi = min(lo + 1, len(values) - 1)
        return values[lo] + (values[hi] - values[lo]) * (x - lo)

    return q(0.1), q(0.5), q(0.9)


def plot(directory):
    with open(os.path.join(directory, "study.json")) as f:
        meta = json.load(f)
    with open(os.path.join(directory, "results.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{directory}/results.csv has no runs")
    study = meta["study"]
    grid = [g["parameter"] for g in study.get("grid", [])]
    random = [r["parameter"] for r in study.get("random", [])]
    header = list(rows[0].keys())
    first = 1 + len(grid) + len(random) + (1 if study.get("vary_seed") else 0)  # index, parameters, seed
    metrics = [h for h in header[first:] if h not in ("outcome", "end_time", "reason")]
    out = os.path.join(directory, "plots")
    os.makedirs(out, exist_ok=True)
    written = []
    completed = [r for r in rows if r["outcome"] == "completed"]

    def points(parameter):
        seen = []
        for r in rows:
            if r[parameter] not in seen:
                seen.append(r[parameter])
        return seen

    if len(grid) == 1:
        p = grid[0]
        keys = points(p)
        numeric = all(not math.isnan(_number(k)) for k in keys)
        xs = [_number(k) if numeric else i for i, k in enumerate(keys)]
        for m in metrics:
            stats = [_quantiles([_number(r[m]) for r in completed if r[p] == k]) for k in keys]
            figure, axis = plt.subplots(figsize=(5, 3.5))
            axis.plot(xs, [s[1] for s in stats], "o-", label="median")
            axis.fill_between(xs, [s[0] for s in stats], [s[2] for s in stats], alpha=0.3, label="10-90 %")
            if not numeric:
                axis.set_xticks(xs, keys)
            positive = [s[1] for s in stats if s[1] > 0]
            if m.startswith(("final_error", "max_error", "rms", "iae", "ise", "effort")) and positive and \
                    max(positive) / min(positive) > 100:
                axis.set_yscale("log")
            axis.set(xlabel=p, ylabel=m, title=f"{m} against {p}")
            axis.grid(True, alpha=0.3)
            axis.legend()
            written.append(_save(figure, os.path.join(out, f"{m}.png")))
    elif len(grid) == 2:
        a, b = grid
        ka, kb = points(a), points(b)
        for m in metrics:
            grid_values = [[_quantiles([_number(r[m]) for r in completed if r[a] == x and r[b] == y])[1] for x in ka]
                           for y in kb]
            figure, axis = plt.subplots(figsize=(5.5, 4))
            image = axis.imshow(grid_values, origin="lower", aspect="auto", cmap="viridis")
            axis.set_xticks(range(len(ka)), ka, rotation=45)
            axis.set_yticks(range(len(kb)), kb)
            axis.set(xlabel=a, ylabel=b, title=f"median {m}")
            figure.colorbar(image, ax=axis)
            written.append(_save(figure, os.path.join(out, f"{m}.png")))
    if random:
        for m in metrics:
            values = [_number(r[m]) for r in completed]
            values = [v for v in values if not math.isnan(v)]
            figure, axis = plt.subplots(figsize=(5, 3.5))
            axis.hist(values, bins=min(50, max(5, len(values) // 5)))
            axis.set(xlabel=m, ylabel="runs", title=f"{m} over {len(values)} runs")
            written.append(_save(figure, os.path.join(out, f"{m}_histogram.png")))
    if random and "converged" in header:
        groups = {}
        for r in rows:
            key = " ".join(r[g] for g in grid) or "all runs"
            groups.setdefault(key, []).append(r.get("converged") == "1")
        figure, axis = plt.subplots(figsize=(max(4, 0.6 * len(groups) + 2), 3.5))
        names = list(groups)
        axis.bar(range(len(names)), [100.0 * sum(v) / len(v) for v in groups.values()])
        axis.set_xticks(range(len(names)), names, rotation=45 if len(names) > 4 else 0)
        axis.set(ylabel="converged (%)", ylim=(0, 100), xlabel=" ".join(grid),
                 title=f"convergence rate (final error below {study.get('converged_below', 0.01)} m)")
        written.append(_save(figure, os.path.join(out, "convergence.png")))
    return written


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: study_plots.py DIR")
    written = plot(sys.argv[1])
    print(f"wrote {len(written)} plots in {os.path.join(sys.argv[1], 'plots')}")


if __name__ == "__main__":
    main()
