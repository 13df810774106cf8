#!/usr/bin/python3
"""Plots bench/results/pareto.csv (run time against alias error, the Pareto front) and
bench/results/bias_search.csv (alias error against the octave-count bias).

Run with Debian's Python, which has matplotlib (the python3 first on PATH may not):

    /usr/bin/python3 bench/plot_pareto.py [--results bench/results]

Writes pareto.png and bias_search.png next to the CSVs.
"""

import argparse
import csv
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FAMILY_STYLE = {
    "default": ("*", "#d62728", "CLI default"),
    "double": ("s", "#7f7f7f", "double kernel"),
    "scalar": ("v", "#8c564b", "scalar (no SIMD)"),
    "point": ("v", "#8c564b", "per-voxel search"),
    "supersample": ("D", "#9467bd", "8 / 27 samples per voxel"),
    "clamp_off": ("X", "#ff7f0e", "no octave clamping"),
    "pbrt": ("P", "#2ca02c", "pbrt's rule (bias 0)"),
    "bias": ("o", "#1f77b4", "biased rules"),
    "fewer_octaves": ("^", "#17becf", "fixed octave counts"),
}

PANELS = [
    ("fbm", 0.5, 1 / 16, "FBm, ω = 0.5, footprint 1/16"),
    ("fbm", 0.5, 1 / 64, "FBm, ω = 0.5, footprint 1/64"),
    ("fbm", 0.85, 1 / 64, "FBm, ω = 0.85, footprint 1/64"),
    ("turbulence", 0.5, 1 / 16, "Turbulence, ω = 0.5, footprint 1/16"),
    ("perlin", 0.5, 1 / 16, "Perlin, footprint 1/16"),
    ("worley_f1", 0.5, 1 / 16, "Worley F1 (exact), footprint 1/16"),
]


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def close(a, b):
    return abs(float(a) - b) < 1e-9


def front(points):
    """Points not dominated (no other is at least as fast and at least as accurate)."""
    out = []
    for p in points:
        dominated = any(
            q is not p and q[0] <= p[0] and q[1] <= p[1] and (q[0] < p[0] or q[1] < p[1]) for q in points
        )
        if not dominated:
            out.append(p)
    return sorted(out)


def plot_pareto(rows, out):
    fig, axes = plt.subplots(2, 3, figsize=(15, 9.2))
    for ax, (mode, omega, footprint, title) in zip(axes.flat, PANELS):
        sel = [
            r for r in rows if r["mode"] == mode and close(r["omega"], omega) and close(r["footprint"], footprint)
        ]
        if not sel:
            ax.set_visible(False)
            continue
        pts = [(float(r["ns_per_voxel"]), max(float(r["alias_err"]), 1e-5), r) for r in sel]
        seen = set()
        for x, y, r in pts:
            marker, color, label = FAMILY_STYLE.get(r["family"], ("o", "k", r["family"]))
            size = 260 if r["family"] == "default" else 55
            ax.scatter(
                x, y, marker=marker, c=color, s=size, zorder=3 if r["family"] == "default" else 2,
                edgecolors="k", linewidths=0.4, label=None if label in seen else label,
            )
            seen.add(label)
        fr = front([(x, y) for x, y, _ in pts])
        ax.step([p[0] for p in fr], [p[1] for p in fr], where="post", color="k", lw=1.0, alpha=0.6,
                zorder=1, label="Pareto front")
        for x, y, r in pts:
            if r["family"] in ("bias", "pbrt", "default", "clamp_off") and mode in ("fbm", "turbulence"):
                ax.annotate(f"{float(r['bias']):+.1f}" if r["family"] != "clamp_off" else "all 8",
                            (x, y), textcoords="offset points", xytext=(5, 4), fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("ns per voxel, one core (into VDB leaves)")
        ax.set_ylabel("alias error (RMS vs band-limited truth, relative)")
        ax.grid(True, which="both", alpha=0.25)
    handles, labels = [], []
    for ax in axes.flat:
        for h, l in zip(*ax.get_legend_handles_labels()):
            if l not in labels:
                handles.append(h)
                labels.append(l)
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=9, frameon=False)
    fig.suptitle("vdbnoise: run time against alias error (32³ grids; bench/vdbnoise_bench)", fontsize=12)
    fig.tight_layout(rect=(0, 0.06, 1, 0.97))
    fig.savefig(out, dpi=110)
    print("wrote", out)


def plot_bias(rows, out):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6), sharey=False)
    for ax, mode in zip(axes, ("fbm", "turbulence")):
        for omega, color in ((0.5, "#1f77b4"), (0.7, "#2ca02c"), (0.85, "#d62728")):
            for footprint, style in ((1 / 16, "-"), (1 / 64, "--")):
                sel = sorted(
                    (float(r["bias"]), float(r["alias_err"]))
                    for r in rows
                    if r["mode"] == mode and close(r["omega"], omega) and close(r["footprint"], footprint)
                )
                if not sel:
                    continue
                ax.plot([b for b, _ in sel], [e for _, e in sel], style, color=color, marker="o", ms=4,
                        label=f"ω = {omega}, footprint 1/{round(1 / footprint)}")
        ax.axvline(1.5 if mode == "fbm" else 0.5, color="k", lw=0.8, alpha=0.5)
        ax.set_yscale("log")
        ax.set_title(f"{'FBm' if mode == 'fbm' else 'Turbulence'}: alias error against octave bias", fontsize=10)
        ax.set_xlabel("bias (octaves added to pbrt's −1 − log₂ footprint)")
        ax.set_ylabel("alias error")
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("wrote", out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = os.path.dirname(os.path.abspath(__file__))
    parser.add_argument("--results", default=os.path.join(here, "results"))
    args = parser.parse_args()
    pareto = os.path.join(args.results, "pareto.csv")
    bias = os.path.join(args.results, "bias_search.csv")
    if os.path.exists(pareto):
        plot_pareto(read(pareto), os.path.join(args.results, "pareto.png"))
    if os.path.exists(bias):
        plot_bias(read(bias), os.path.join(args.results, "bias_search.png"))


if __name__ == "__main__":
    main()
