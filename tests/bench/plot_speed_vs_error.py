#!/usr/bin/env python3
"""Plots docs/bench/speed_vs_error.csv (from speed_vs_error) as relative RMSE against wall time,
log-log, one panel per scene, one line per configuration; Mitsuba's curves from
docs/bench/mitsuba_soft_shadows.csv and mitsuba_soft_shadows_large.csv give one more panel per
scene, beside Specula's sobol curves from the same run_mitsuba_comparison.sh run.

Needs matplotlib (not run by CI):
  python3 -m venv /tmp/mitsuba-venv && /tmp/mitsuba-venv/bin/pip install matplotlib
  /tmp/mitsuba-venv/bin/python tests/bench/plot_speed_vs_error.py
"""
import argparse
import csv
import io
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from PIL import Image  # noqa: E402  (matplotlib depends on Pillow)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

SAMPLER_COLOURS = {"random": "tab:red", "stratified": "tab:blue", "sobol": "tab:green"}
TITLES = {
    "area_plane": "area_plane: unoccluded area light over a diffuse plane\n(reference: closed form)",
    "soft_shadows": "soft_shadows: spheres on a floor under an area light\n(reference: 16384 spp render)",
    "glass_mirror": "glass_mirror: Fresnel glass sphere, mirror, area light\n(reference: 16384 spp render)",
    "soft_shadows_large": "soft_shadows_large: two spheres on a floor, 512x384, mostly lit\n(reference: 4096 spp render)",
}


def read_specula(path):
    """scene -> label -> (style, [(t, e)]) in the CSV's order (spp up, or target down)."""
    curves = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["mode"] not in ("fixed", "adaptive"):
                continue
            s = row["scene"]
            adaptive = row["mode"] == "adaptive"
            solid = row["light_sampling"] == "solid_angle"
            label = ("adaptive " if adaptive else "") + f"{row['sampler']} {row['light_sampling']}"
            if row.get("direct_estimator") == "control_variate":
                label += " cv"
            if adaptive:
                style = dict(color=SAMPLER_COLOURS[row["sampler"]], linestyle=":" if solid else (0, (1, 1, 4, 1)),
                             marker="s" if solid else "D", markersize=4, linewidth=1.6, markerfacecolor="white")
            else:
                style = dict(color=SAMPLER_COLOURS[row["sampler"]], linestyle="-" if solid else "--",
                             marker="o" if solid else "^", markersize=3.5, linewidth=1.3)
            if label.endswith(" cv"):  # the control variate: same colour and line, star markers
                style.update(marker="*", markersize=6)
            curves.setdefault(s, {}).setdefault(label, (style, []))[1].append(
                (float(row["time_s"]), float(row["rel_rmse"])))
    return curves


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--csv", default=os.path.join(ROOT, "docs/bench/speed_vs_error.csv"))
    ap.add_argument("--mitsuba-csv", nargs="*",
                    default=[os.path.join(ROOT, "docs/bench", f) for f in
                             ("mitsuba_soft_shadows.csv", "mitsuba_soft_shadows_large.csv")])
    ap.add_argument("--specula-comparison-csv", nargs="*",
                    default=[os.path.join(ROOT, "docs/bench", f) for f in
                             ("mitsuba_comparison_specula.csv", "mitsuba_comparison_specula_large.csv")])
    ap.add_argument("--out", default=os.path.join(ROOT, "docs/bench/speed_vs_error.png"))
    args = ap.parse_args()

    curves = read_specula(args.csv)
    scenes = list(curves)
    mitsuba = {}
    mcol = {"independent": "black", "stratified": "dimgray", "multijitter": "tab:purple", "ldsampler": "tab:brown"}
    for path in (p for p in args.mitsuba_csv if os.path.exists(p)):
        with open(path) as f:
            for row in csv.DictReader(f):
                label = f"Mitsuba {row['sampler']} {row['integrator']}"
                style = dict(color=mcol.get(row["sampler"], "black"),
                             linestyle="-" if row["integrator"] == "mis" else "-.", marker="x", markersize=4.5,
                             linewidth=1.1)
                mitsuba.setdefault(row["scene"], {}).setdefault(label, (style, []))[1].append(
                    (float(row["time_s"]), float(row["rel_rmse"])))

    # Specula's curves for the Mitsuba panel: from the same run_mitsuba_comparison.sh run when there.
    same_run = {}
    for path in (p for p in args.specula_comparison_csv if os.path.exists(p)):
        same_run.update(read_specula(path))
    panels = [(s, TITLES.get(s, s), curves[s]) for s in scenes]
    for s, m in mitsuba.items():
        if s in curves:  # Specula's sobol curves against every Mitsuba configuration
            mine = {k: v for k, v in same_run.get(s, curves[s]).items() if "sobol" in k}
            mine = {("Specula " + k): v for k, v in mine.items()}
            panels.append((s, f"{s}: Specula (sobol) against Mitsuba 3 scalar_rgb direct\n(same reference, both 2 threads)",
                           {**mine, **m}))
    cols = 2 if len(panels) > 1 else 1
    rows = (len(panels) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(8.0 * cols, 6.2 * rows), squeeze=False)
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    for ax, (s, title, lines) in zip(axes.flat, panels):
        for label, (style, pts) in lines.items():
            ax.plot([p[0] for p in pts], [p[1] for p in pts], label=label, **style)
        for target in (0.05, 0.01):
            ax.axhline(target, color="0.55", linewidth=0.8, linestyle=(0, (4, 4)))
            ax.annotate(f"{target:.0%}", xy=(1.0, target), xycoords=("axes fraction", "data"), xytext=(3, 0),
                        textcoords="offset points", va="center", fontsize=8, color="0.35")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time per image, s (median of 3; 2 threads)")
        ax.set_ylabel("relative RMSE of luminance")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="major", alpha=0.35)
        ax.grid(True, which="minor", alpha=0.12)
        ax.legend(fontsize=7, loc="lower left", ncol=2 if len(lines) > 8 else 1, framealpha=0.85)
    fig.suptitle("Error against time. Fixed: spp 1, 2, 4 ... 128 along each line; "
                 "adaptive: target_error 0.2 ... 0.01, at most 1024 spp; cv: the control variate (star markers)",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.975))  # room for the suptitle
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    # A 256-colour palette keeps the committed PNG small; the plot has few colours.
    Image.open(buf).convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(args.out, optimize=True)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
