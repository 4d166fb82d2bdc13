#!/usr/bin/python3
"""The learning curve of a `legipulate optimize` folder.

  tools/plot_optimize.py DIR [--out FILE.png]

reads DIR/history.json and writes DIR/learning_curve.png (or FILE.png): every
candidate's fitness against its generation (ruled-out candidates, fitness -1,
as crosses at the bottom), the generation's best and mean (of those not ruled out), the best so far,
and generation 0 (the behaviour as it is) as a dashed line.
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder")
    p.add_argument("--out", default=None)
    a = p.parse_args()
    path = os.path.join(a.folder, "history.json")
    try:
        with open(path) as f:
            h = json.load(f)
    except (OSError, ValueError) as e:
        print(f"plot_optimize.py: {path}: {e}", file=sys.stderr)
        return 2
    gens = h["generations"]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    xs, ys, rx = [], [], []
    for g in gens:
        for c in g["candidates"]:
            if c["ruled_out"]:
                rx.append(g["generation"])
            else:
                xs.append(g["generation"])
                ys.append(c["fitness"])
    ax.scatter(xs, ys, s=14, color="0.55", label="candidate")
    if rx:
        lo = min(ys) if ys else 0
        ax.scatter(rx, [lo - 0.05] * len(rx), marker="x", color="tab:red",
                   label="ruled out (shutdown, fall or error)")
    gx = [g["generation"] for g in gens]
    ax.plot(gx, [g["best_fitness"] for g in gens], "o-", color="tab:blue", label="generation's best")
    def safe_mean(g):
        fs = [c["fitness"] for c in g["candidates"] if not c["ruled_out"]]
        return sum(fs) / len(fs) if fs else float("nan")

    ax.plot(gx, [safe_mean(g) for g in gens], "-", color="tab:cyan", alpha=0.7,
            label="generation's mean (not ruled out)")
    ax.plot(gx, [g["best_so_far"] for g in gens], "-", color="black", lw=2, label="best so far")
    ax.axhline(gens[0]["best_fitness"], ls="--", color="tab:orange",
               label=f"{h['behaviour']} as it is")
    keys = ", ".join(v["key"] for v in h["vary"])
    ax.set_title(f"optimize {h['behaviour']} ({h['algorithm']}): {keys}", fontsize=9)
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness: clear rate - 0.1 x mean peak / 3200")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    out = a.out or os.path.join(a.folder, "learning_curve.png")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
