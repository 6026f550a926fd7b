#!/usr/bin/env python3
"""Mitsuba 3 on Specula's soft-shadow benchmark scene: time against error, same reference.

Not a test and not run by CI. Needs `pip install mitsuba numpy` (a venv: see
tests/bench/run_mitsuba_comparison.sh, which sets one up in /tmp/mitsuba-venv).

The scene is translated from Specula's JSON (tests/bench/scenes/soft_shadows.json): the same
perspective camera (fov along y), rectangles, spheres, diffuse BSDFs with the same reflectance and
one one-sided rectangular area emitter with the same radiance; hdrfilm with the same resolution,
pixel_format rgb, rfilter box; variant scalar_rgb; the `direct` integrator.

1. Cross-validation: a high-spp Mitsuba image (two independent halves, so its own noise is
   measured) against Specula's reference EXR (docs/bench/reference/soft_shadows.exr): mean
   luminance, per-pixel relative RMSE, and the bias left after both noises are taken out.
2. Speed: mi.render wall time (scene loading excluded and reported separately, one untimed
   warm-up render first), median of --reps runs interleaved over the configurations, relative RMSE
   of luminance against the same reference. Configurations: samplers independent, stratified,
   multijitter, ldsampler x direct with MIS (emitter_samples = bsdf_samples = 1, Mitsuba's default)
   or emitter sampling only (bsdf_samples = 0).
3. With --specula-csv: for 5% and 2% relative RMSE, Specula's best configuration time against
   Mitsuba's best, interpolated in log-log, and the ratio.
"""
import argparse
import csv
import json
import math
import os
import statistics
import sys
import time

import numpy as np

import mitsuba as mi

mi.set_variant("scalar_rgb")
import drjit as dr  # noqa: E402  (after set_variant)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
LUM = np.array([0.2126, 0.7152, 0.0722])  # the same weights as Specula's luminance()


def colour(v):
    return [float(v)] * 3 if isinstance(v, (int, float)) else [float(x) for x in v]


def rectangle_to_world(corner, eu, ev):
    """Mitsuba's rectangle is [-1,1]^2 at z = 0 with normal +z: map it onto corner + [0,1]^2 (eu, ev),
    normal along eu x ev (the side a Specula area light emits on)."""
    corner, eu, ev = (np.array(x, dtype=float) for x in (corner, eu, ev))
    n = np.cross(eu, ev)
    n /= np.linalg.norm(n)
    c = corner + 0.5 * eu + 0.5 * ev
    m = np.identity(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = 0.5 * eu, 0.5 * ev, n, c
    return mi.ScalarTransform4f(m.tolist())


def scene_dict(spec, sampler="independent", integrator="mis"):
    img, cam = spec["image"], spec["camera"]
    if cam.get("fov_axis", "vertical") != "vertical":
        raise SystemExit("only fov_axis vertical is translated")
    if any(c != 0 for c in colour(spec.get("background", 0))):
        raise SystemExit("only a black background is translated")
    materials = spec.get("materials", {})

    def bsdf(m):
        m = materials[m] if isinstance(m, str) else m
        for k in ("specular", "reflect", "transmit", "normal_map"):
            if m.get(k, 0) not in (0, None):
                raise SystemExit(f"material key {k} is not translated (diffuse only)")
        return {"type": "diffuse", "reflectance": {"type": "rgb", "value": colour(m.get("color", 0.5))}}

    d = {
        "type": "scene",
        "integrator": {"type": "direct"} if integrator == "mis" else
                      {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {
            "type": "perspective",
            "fov": float(cam.get("fov_deg", 40)),
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(origin=cam["position"], target=cam["look_at"],
                                                       up=cam.get("up", [0, 1, 0])),
            "film": {"type": "hdrfilm", "width": img["width"], "height": img["height"],
                     "pixel_format": "rgb", "rfilter": {"type": "box"}},
            "sampler": {"type": sampler, "sample_count": 4},
        },
    }
    for i, o in enumerate(spec["objects"]):
        if o["type"] == "sphere":
            d[f"object{i}"] = {"type": "sphere", "center": o["center"], "radius": float(o["radius"]),
                               "bsdf": bsdf(o["material"])}
        elif o["type"] == "rectangle":
            d[f"object{i}"] = {"type": "rectangle", "to_world": rectangle_to_world(o["corner"], o["edge_u"], o["edge_v"]),
                               "bsdf": bsdf(o["material"])}
        else:
            raise SystemExit(f"object type {o['type']} is not translated")
    for i, l in enumerate(spec.get("lights", [])):
        if l["type"] != "area" or l.get("two_sided", False):
            raise SystemExit("only one-sided area lights are translated")
        d[f"light{i}"] = {"type": "rectangle", "to_world": rectangle_to_world(l["corner"], l["edge_u"], l["edge_v"]),
                          "emitter": {"type": "area", "radiance": {"type": "rgb", "value": colour(l["radiance"])}}}
    return d


def luminance(img):
    return np.asarray(img, dtype=np.float64)[:, :, :3] @ LUM


def rel_rmse(lum, ref):
    return float(np.sqrt(np.mean((lum - ref) ** 2)) / np.mean(ref))


def render(scene, spp, seed, cpu=None):
    c0, t0 = time.process_time(), time.perf_counter()
    img = mi.render(scene, spp=spp, seed=seed)
    dt = time.perf_counter() - t0
    if cpu is not None:
        cpu.append(time.process_time() - c0)
    return np.array(img), dt


def time_to_reach(curve, target):
    """curve: [(time, err)] ordered by effort. First crossing, log-log interpolation.
    None: not reached; negative: already below at the first point."""
    for i, (t, e) in enumerate(curve):
        if e > target:
            continue
        if i == 0:
            return -t
        t0, e0 = curve[i - 1]
        f = 1.0 if e == e0 else (math.log(target) - math.log(e0)) / (math.log(e) - math.log(e0))
        return math.exp(math.log(t0) + f * (math.log(t) - math.log(t0)))
    return None


def fmt(t):
    if t is None:
        return "not reached"
    return f"<={-t * 1e3:.1f} ms" if t < 0 else f"{t * 1e3:.1f} ms"


def specula_curves(path, scene_name, column="time_s"):
    curves = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["scene"] != scene_name or row["mode"] not in ("fixed", "adaptive"):
                continue
            label = ("adaptive " if row["mode"] == "adaptive" else "") + f"{row['sampler']} {row['light_sampling']}"
            estimator = row.get("direct_estimator", "sampled")
            if estimator != "sampled":  # each estimator its own curve, all of them candidates for best
                label += " cv" if estimator == "control_variate" else f" {estimator}"
            curves.setdefault(label, []).append((float(row[column]), float(row["rel_rmse"])))
    return curves


def best(curves, target):
    """The configuration with the least time to reach target (a point already below it counts at its time)."""
    found = [(abs(t), label, t) for label, c in curves.items() if (t := time_to_reach(c, target)) is not None]
    return min(found) if found else None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default=os.path.join(ROOT, "tests/bench/scenes/soft_shadows.json"))
    ap.add_argument("--reference", default=os.path.join(ROOT, "docs/bench/reference/soft_shadows.exr"))
    ap.add_argument("--csv", default=os.path.join(ROOT, "docs/bench/mitsuba_soft_shadows.csv"))
    ap.add_argument("--max-spp", type=int, default=256)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--validate-spp", type=int, default=4096, help="total spp of the cross-validation image")
    ap.add_argument("--threads", type=int, default=0, help="0: Dr.Jit's default (all cores)")
    ap.add_argument("--samplers", default="independent,stratified,multijitter,ldsampler")
    ap.add_argument("--integrators", default="mis,emitter")
    ap.add_argument("--specula-csv", help="Specula's speed_vs_error CSV to compare with")
    ap.add_argument("--save-validation", help="write the cross-validation image (EXR) here")
    args = ap.parse_args()

    if args.threads:
        dr.set_thread_count(args.threads)
    threads = dr.thread_count()
    with open(args.scene) as f:
        spec = json.load(f)
    scene_name = os.path.splitext(os.path.basename(args.scene))[0]
    ref_img = np.array(mi.Bitmap(args.reference))
    ref = luminance(ref_img)
    if ref.shape != (spec["image"]["height"], spec["image"]["width"]):
        raise SystemExit(f"reference {args.reference} is {ref.shape}, the scene wants "
                         f"{spec['image']['height']}x{spec['image']['width']}")
    ref_meta = os.path.splitext(args.reference)[0] + ".txt"
    ref_noise = float(open(ref_meta).read().split("\n")[1]) if os.path.exists(ref_meta) else float("nan")
    print(f"mitsuba {mi.__version__}, variant {mi.variant()}, {threads} threads; scene {args.scene}")
    print(f"reference {args.reference}: mean luminance {ref.mean():.6f}, its own rel RMSE ~ {ref_noise:.5f}")

    samplers = args.samplers.split(",")
    integrators = args.integrators.split(",")
    scenes, load_times = {}, {}
    for s in samplers:
        for integ in integrators:
            t0 = time.perf_counter()
            scenes[(s, integ)] = mi.load_dict(scene_dict(spec, s, integ))
            load_times[(s, integ)] = time.perf_counter() - t0
    print("scene load (excluded from render times): " +
          ", ".join(f"{s}/{i} {t * 1e3:.1f} ms" for (s, i), t in load_times.items()))
    base = scenes[(samplers[0], integrators[0])]
    render(base, 1, 0)  # warm-up, untimed

    # 1. Cross-validation.
    half = max(1, args.validate_spp // 2)
    a, ta = render(base, half, 1001)
    b, tb = render(base, half, 1002)
    la, lb = luminance(a), luminance(b)
    lm = 0.5 * (la + lb)
    own_noise = 0.5 * rel_rmse(la, lb) * lb.mean() / lm.mean()
    diff = rel_rmse(lm, ref)
    bias = math.sqrt(max(0.0, diff ** 2 - own_noise ** 2 - (0 if math.isnan(ref_noise) else ref_noise ** 2)))
    print(f"\ncross-validation ({samplers[0]}/{integrators[0]}, {2 * half} spp in two halves, {ta + tb:.1f} s):")
    print(f"  mean luminance: mitsuba {lm.mean():.6f}, specula reference {ref.mean():.6f}, "
          f"ratio {lm.mean() / ref.mean():.5f}")
    print(f"  per-pixel rel RMSE mitsuba vs specula {diff:.5f}; mitsuba's own noise {own_noise:.5f}, "
          f"the reference's {ref_noise:.5f}; left over (bias) {bias:.5f}")
    for name, sl in (("lit floor (top rows)", np.s_[:20, :]), ("left half", np.s_[:, :80]), ("right half", np.s_[:, 80:])):
        print(f"  {name}: mean ratio {lm[sl].mean() / ref[sl].mean():.5f}")
    if args.save_validation:
        mi.Bitmap(0.5 * (a + b)).write(args.save_validation)
    if abs(lm.mean() / ref.mean() - 1) > 0.01:
        print("  WARNING: mean luminance differs by more than 1%")

    # 2. Speed against error.
    configs = []
    for s in samplers:
        # stratified and multijitter round the count up to a square, ldsampler to a power of 4
        square = s in ("stratified", "multijitter", "ldsampler")
        spps, n = [], 1
        while n <= args.max_spp:
            if (not square or int(math.isqrt(n)) ** 2 == n) and not (s == "ldsampler" and n == 1):  # it takes 4
                spps.append(n)
            n *= 2
        for integ in integrators:
            for spp in spps:
                configs.append({"sampler": s, "integrator": integ, "spp": spp, "times": [], "cpu": [], "err": None})
    for rep in range(args.reps):
        t0 = time.perf_counter()
        for c in configs:
            img, dt = render(scenes[(c["sampler"], c["integrator"])], c["spp"], 0, c["cpu"])
            c["times"].append(dt)
            c["actual_spp"] = scenes[(c["sampler"], c["integrator"])].sensors()[0].sampler().sample_count()
            e = rel_rmse(luminance(img), ref)
            if c["err"] is None:
                c["err"] = e
            elif abs(c["err"] - e) > 1e-12:
                c["varies"] = True
        print(f"[mitsuba] rep {rep + 1}/{args.reps}: {len(configs)} renders in {time.perf_counter() - t0:.1f} s",
              file=sys.stderr)

    os.makedirs(os.path.dirname(os.path.abspath(args.csv)), exist_ok=True)
    with open(args.csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "renderer", "sampler", "integrator", "spp", "actual_spp", "time_s", "time_min_s", "time_max_s",
                    "cpu_s", "load_s", "rel_rmse", "efficiency", "threads", "reps", "validation_mean_ratio",
                    "validation_rel_rmse", "validation_bias"])
        for c in configs:
            t = statistics.median(c["times"])
            w.writerow([scene_name, f"mitsuba {mi.__version__} {mi.variant()}", c["sampler"], c["integrator"],
                        c["spp"], c["actual_spp"], f"{t:.6f}", f"{min(c['times']):.6f}", f"{max(c['times']):.6f}",
                        f"{statistics.median(c['cpu']):.6f}",
                        f"{load_times[(c['sampler'], c['integrator'])]:.6f}", f"{c['err']:.6g}",
                        f"{1.0 / (c['err'] ** 2 * t):.6g}", threads, args.reps,
                        f"{lm.mean() / ref.mean():.6f}", f"{diff:.6g}", f"{bias:.6g}"])

    curves = {}
    for c in configs:
        curves.setdefault(f"{c['sampler']} {c['integrator']}", []).append((statistics.median(c["times"]), c["err"]))
    print(f"\n== mitsuba, {scene_name}: {threads} threads, median of {args.reps} ==")
    print(f"| {'configuration':24} | {'time to 5%':>12} | {'time to 2%':>12} | {'time to 1%':>12} | "
          f"{'err @ max':>9} | {'1/(err^2 t)':>11} |")
    print(f"|{'-' * 26}|{'-' * 14}|{'-' * 14}|{'-' * 14}|{'-' * 11}|{'-' * 13}|")
    for label, c in curves.items():
        eff = max(1.0 / (e * e * t) for t, e in c)
        print(f"| {label:24} | {fmt(time_to_reach(c, 0.05)):>12} | {fmt(time_to_reach(c, 0.02)):>12} | "
              f"{fmt(time_to_reach(c, 0.01)):>12} | {c[-1][1]:9.4f} | {eff:11.4g} |")
    wall, cpu = sum(sum(c["times"]) for c in configs), sum(sum(c["cpu"]) for c in configs)
    print(f"CPU time / (wall time x {threads} threads) over these renders: {100 * cpu / (wall * threads):.0f}% "
          "(below 100%: other load on the machine)")
    print(f"wrote {args.csv}")

    # 3. The ratio: on the median wall time (the headline), and on the fastest of the runs and on
    # process CPU time, which other load on the machine disturbs less.
    if args.specula_csv:
        mcurves = {"median wall": curves, "min wall": {}, "CPU": {}}
        for c in configs:
            label = f"{c['sampler']} {c['integrator']}"
            mcurves["min wall"].setdefault(label, []).append((min(c["times"]), c["err"]))
            mcurves["CPU"].setdefault(label, []).append((statistics.median(c["cpu"]), c["err"]))
        print(f"\n== Specula against Mitsuba at equal error ({scene_name}; both {threads} threads) ==")
        print(f"| {'rel RMSE':8} | {'time':11} | {'Specula best':38} | {'Mitsuba best':30} | {'ratio':>7} |")
        print(f"|{'-' * 10}|{'-' * 13}|{'-' * 40}|{'-' * 32}|{'-' * 9}|")
        for kind, column in (("median wall", "time_s"), ("min wall", "time_min_s"), ("CPU", "cpu_s")):
            sp = specula_curves(args.specula_csv, scene_name, column)
            for target in (0.05, 0.02, 0.01):
                bs, bm = best(sp, target), best(mcurves[kind], target)
                if not bs or not bm:
                    print(f"| {target:8.0%} | {kind:11} | {'not reached' if not bs else bs[1]:38} | "
                          f"{'not reached' if not bm else bm[1]:30} | {'-':>7} |")
                    continue
                note = " (a bound: first point already below)" if bs[2] < 0 or bm[2] < 0 else ""
                print(f"| {target:8.0%} | {kind:11} | {bs[1] + ' ' + fmt(bs[2]):38} | {bm[1] + ' ' + fmt(bm[2]):30} | "
                      f"{bs[0] / bm[0]:7.3f} |{note}")
        print("ratio = Specula time / Mitsuba time (the goal: at most 0.1)")


if __name__ == "__main__":
    main()
