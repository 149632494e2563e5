#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
# `make bench`: runs `ballmap map` then `ballmap fit --iga-check 3` on every ../shared/data/tets/*_L.mesh
# and writes one JSON line per model (the reports plus wall time and peak memory) and Markdown
# tables: the map and flip repair beside the paper's Table 1, the repair's p95 ratio, the fit. Usage: map_bench.py BALLMAP_EXE DATA_DIR OUT_DIR [--pattern GLOB] [--reuse-maps]
import argparse
import glob
import json
import os
import platform
import subprocess
import sys
import time

# Su et al. 2016, Table 1: vertices, tets, Newton iterations, total seconds, flipped tets.
PAPER = {
    "david_head": (19984, 90576, 24, 17758, 0),
    "bunny": (22466, 116740, 386, 151084, 13),
    "duck": (20320, 96873, 63, 31634, 4),
    "bimba": (21700, 89282, 58, 35304, 9),
    "lion_vase": (20874, 97132, 50, 33257, 4),  # the paper's Lion-cup
}

ap = argparse.ArgumentParser()
ap.add_argument("exe")
ap.add_argument("data")
ap.add_argument("out")
ap.add_argument("--pattern", default="*_L.mesh")
ap.add_argument("--reuse-maps", action="store_true",
                help="keep the ball meshes and map reports an earlier run left in OUT_DIR (refit only; the map "
                     "table then repeats that run's figures)")
args = ap.parse_args()

models = sorted(glob.glob(os.path.join(args.data, "tets", args.pattern)))
if not models:
    print("no models matching %s in %s/tets: is ../shared/data beside the clone?" % (args.pattern, args.data))
    sys.exit(1)
os.makedirs(args.out, exist_ok=True)
lines_path = os.path.join(args.out, "map.jsonl")
if args.reuse_maps and os.path.exists(lines_path):
    os.replace(lines_path, lines_path + ".previous")  # the reused maps' wall time and memory
rows = []
with open(lines_path, "w") as lines:
    for path in models:
        name = os.path.basename(path)[: -len(".mesh")]
        report = os.path.join(args.out, name + ".json")
        log_path = os.path.join(args.out, name + ".log")
        reused = args.reuse_maps and os.path.exists(report) and os.path.exists(os.path.join(args.out, name + ".vtu"))
        if reused:
            previous = {}
            for line in open(lines_path + ".previous") if os.path.exists(lines_path + ".previous") else []:
                if json.loads(line).get("model") == name:
                    previous = json.loads(line)
            wall, peak_mib = previous.get("wall_seconds", float("nan")), previous.get("peak_rss_mib", float("nan"))
            open(log_path, "w").write("map reused from an earlier run\n")
        else:
            t0 = time.perf_counter()
            with open(log_path, "w") as log:
                child = subprocess.Popen([args.exe, "map", path, "-o", os.path.join(args.out, name + ".vtu"),
                                          "--report", report, "--svg", os.path.join(args.out, name + "-svg")],
                                         stdout=subprocess.DEVNULL, stderr=log)
                _, status, usage = os.wait4(child.pid, 0)  # this child's own peak memory
            wall = time.perf_counter() - t0
            peak_mib = usage.ru_maxrss / 1024
            code = os.waitstatus_to_exitcode(status)
            if code != 0:
                err = open(log_path).read().strip()
                print("%s: ballmap map failed (%d): %s" % (name, code, err[-400:]))
                rows.append({"model": name, "failed": err[-200:]})
                continue
        r = json.load(open(report))
        # The spline of the inverse map and its Poisson check over three levels (the third by multigrid PCG).
        fit_report = os.path.join(args.out, name + "-fit.json")
        t1 = time.perf_counter()
        with open(log_path, "a") as log:
            fit_code = subprocess.call([args.exe, "fit", os.path.join(args.out, name + ".vtu"), "-o",
                                        os.path.join(args.out, name + ".xml"), "--report", fit_report,
                                        "--iga-check", "3"], stdout=subprocess.DEVNULL, stderr=log)
        if fit_code == 0:
            r.update(json.load(open(fit_report)))
            r["fit"]["wall_seconds"] = time.perf_counter() - t1
        # The same layout and control points (the OMT fit's knot lines) on the harmonic map: the
        # paper's promised comparison, of the fits themselves (no surface pass, which pulls either
        # fit's boundary onto the surface whatever map it came from; the table takes the OMT fit's
        # figures from before its surface pass).
        harmonic_report = os.path.join(args.out, name + "-fit-harmonic.json")
        with open(log_path, "a") as log:
            if subprocess.call([args.exe, "fit", os.path.join(args.out, name + ".vtu"), "-o",
                                os.path.join(args.out, name + "-harmonic.xml"), "--map", "harmonic", "--report",
                                harmonic_report, "--knot-lines", fit_report, "--surface-above", "0"], stdout=subprocess.DEVNULL, stderr=log) == 0:
                r["fit_harmonic"] = json.load(open(harmonic_report))["fit"]
        r["model"] = name
        r["wall_seconds"] = wall
        r["peak_rss_mib"] = peak_mib
        lines.write(json.dumps(r) + "\n")
        rows.append(r)
        print("%s: %.2f s, OMT %d iterations, %.3g max rel error" %
              (name, wall, r["omt"]["newton_iterations"], r["omt"]["max_rel_cell_error"]))

md = ["Machine: %s, %d cores (%s)." % (platform.node(), os.cpu_count(), platform.processor() or platform.machine()),
      "",
      "| model | V | T | sphere s | folds | harmonic s | harmonic inverted | OMT iters | OMT s | max rel err | empty | map inverted | repair: inverted | repair: folded | repair s | vol p95 harm | vol p95 OMT | wall s | peak MiB | paper iters | paper s | paper flips |",
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
for r in rows:
    if "failed" in r:
        md.append("| %s | failed: %s |" % (r["model"], r["failed"].replace("|", "/")))
        continue
    base = r["model"].rsplit("_", 1)[0]
    paper = PAPER.get(base) if r["model"].endswith("_L") else None  # Table 1 models are L-sized
    p = ("%d | %d | %d" % paper[2:5]) if paper else "– | – | –"
    f = r["map"].get("flipfix")
    repair = ("%d → %d | %d → %d | %.2f" % (f["inverted_tets_before"], f["inverted_tets_after"],
                                            f["folded_triangles_before"], f["folded_triangles_after"], f["seconds"])
              if f else "– | – | –")
    md.append("| %s | %d | %d | %.2f | %d | %.2f | %d | %d | %.2f | %.1e | %d | %d | %s | %.3f | %.3f | %.1f | %s | %s |" % (
        r["model"], r["input"]["vertices"], r["input"]["tets"], r["sphere_map"]["seconds"],
        r["sphere_map"]["folded_triangles"], r["harmonic_map"]["seconds"], r["harmonic_map"]["inverted_tets"],
        r["omt"]["newton_iterations"], r["omt"]["seconds"], r["omt"]["max_rel_cell_error"], r["omt"]["empty_cells"],
        r["map"]["inverted_tets"], repair, r["harmonic_map"]["volume_distortion"]["p95"], r["map"]["volume_distortion"]["p95"],
        r["wall_seconds"], "%.0f" % r["peak_rss_mib"], p))
md += ["", "Flip repair: p95 |log volume ratio| of the map before → after the repair (ratio; target ≤ 1.1).", "",
       "| model | before | after | ratio |", "|---|---|---|---|"]
for r in rows:
    if "failed" in r or "before_repair" not in r["map"]:
        continue
    b, a = r["map"]["before_repair"]["p95_abs_log_volume_ratio"], r["map"]["p95_abs_log_volume_ratio"]
    md.append("| %s | %.3f | %.3f | %.2f |" % (r["model"], b, a, a / b))
md += ["", "Spline fit (seven patches, degree 3, 8 elements per patch direction, knot spans halved under boundary"
       " elements farther than 1.5 % of the diagonal from the surface) and iga-check (3 levels: rates"
       " level 0→1, 1→2). Done when: det J > 0 at every sampled point and no element proved negative between"
       " them, boundary rms ≤ 0.5 % and max ≤ 2 % of the diagonal, min scaled Jacobian ≥ 0.01, and the last L2 / H1"
       " rates ≥ p + 1 − 0.15 / p − 0.15. p1: the scaled Jacobian's first percentile over the Gauss points.", "",
       "| model | control points | fit s | boundary rms / max (of diagonal) | volume error | min det J | min scaled J (before the quality pass), p1 | det J ≤ 0 points | det J > 0 proved: elements (negative), lower bound | iga L2 rates | iga H1 rates | iga s | done when |",
       "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]


def done_when(f, g):
    """The issue's criteria this fit misses (empty: all met)."""
    missed = []
    if f["nonpositive_jacobian_points"] > 0 or f["jacobian_certificate"]["negative"] > 0:
        missed.append("det J")
    if f["boundary_rms_error_rel"] > 0.005:
        missed.append("rms")
    if f["boundary_max_error_rel"] > 0.02:
        missed.append("max")
    if f["min_scaled_jacobian"] < 0.01:
        missed.append("scaled J")
    p = f["degree"]
    if not g.get("l2_rates") or len(g["l2_rates"]) < 2:
        missed.append("levels")
    elif g["l2_rates"][-1] < p + 1 - 0.15 or g["h1_rates"][-1] < p - 0.15:
        missed.append("rates")
    return "yes" if not missed else "no: " + ", ".join(missed)


for r in rows:
    if "failed" in r or "fit" not in r:
        continue
    f, g = r["fit"], r.get("iga_check", {})
    l2 = ", ".join("%.2f" % x for x in g.get("l2_rates", [])) or "–"
    h1 = ", ".join("%.2f" % x for x in g.get("h1_rates", [])) or "–"
    before = (f.get("improve") or {}).get("min_scaled_jacobian_before", f["min_scaled_jacobian"])
    c = f["jacobian_certificate"]
    md.append("| %s | %d | %.1f | %.2e / %.2e | %.1e | %.2e | %.3f (%.3f), %.3f | %d | %d of %d (%d), %.1e | %s | %s | %.0f | %s |" % (
        r["model"], f["control_points"], f["seconds"], f["boundary_rms_error_rel"], f["boundary_max_error_rel"],
        f["volume_error_rel"], f["min_det_j"], f["min_scaled_jacobian"], before, f["p1_scaled_jacobian"], f["nonpositive_jacobian_points"],
        c["certified"], c["elements"], c["negative"], c["min_det_j_lower_bound"], l2, h1, g.get("seconds", 0), done_when(f, g)))
md += ["", "Fit time per phase (seconds; the fit's phase_seconds): the refinement's least-squares fits, the"
       " attempts' least squares, their untangling (with quality checks and certificate repair), the quality"
       " pass, the surface pass, the final boundary error; the median and largest fit time below the table.", "",
       "| model | refinement | least squares | untangling | quality | surface | boundary | fit |",
       "|---|---|---|---|---|---|---|---|"]
fit_seconds = []
for r in rows:
    if "failed" in r or "fit" not in r or "phase_seconds" not in r["fit"]:
        continue
    f = r["fit"]
    p = f["phase_seconds"]
    fit_seconds.append(f["seconds"])
    md.append("| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |" % (
        r["model"], p["refinement"], p["least_squares"], p["untangling"], p["quality"], p["surface"], p["boundary"],
        f["seconds"]))
if fit_seconds:
    fit_seconds.sort()
    m = len(fit_seconds)
    median = fit_seconds[m // 2] if m % 2 else 0.5 * (fit_seconds[m // 2 - 1] + fit_seconds[m // 2])
    md += ["", "Fit time: median %.0f s, largest %.0f s over %d models." % (median, fit_seconds[-1], m)]
md += ["", "Fitting the harmonic map vs the OMT map (same layout and control points; both before the surface pass).", "",
       "| model | boundary rms harmonic / OMT | boundary max harmonic / OMT | volume error harmonic / OMT | min scaled J harmonic / OMT | det J ≤ 0 points harmonic / OMT |",
       "|---|---|---|---|---|---|"]
for r in rows:
    if "failed" in r or "fit" not in r or "fit_harmonic" not in r:
        continue
    h, o = r["fit_harmonic"], dict(r["fit"])
    sp = o.get("surface") or {}
    if sp.get("kept"):  # the OMT fit as it was before its surface pass
        for k in ["boundary_rms_error_rel", "boundary_max_error_rel", "volume_error_rel", "min_scaled_jacobian"]:
            o[k] = sp[k.replace("_rel", "") + "_rel_before" if k.endswith("_rel") else k + "_before"]
    md.append("| %s | %.2e / %.2e | %.2e / %.2e | %.1e / %.1e | %.3f / %.3f | %d / %d |" % (
        r["model"], h["boundary_rms_error_rel"], o["boundary_rms_error_rel"], h["boundary_max_error_rel"],
        o["boundary_max_error_rel"], h["volume_error_rel"], o["volume_error_rel"], h["min_scaled_jacobian"],
        o["min_scaled_jacobian"], h["nonpositive_jacobian_points"], o["nonpositive_jacobian_points"]))
table = os.path.join(args.out, "map.md")
open(table, "w").write("\n".join(md) + "\n")
print("\n".join(md))
print("\nwrote %s and %s" % (lines_path, table))
sys.exit(1 if any("failed" in r for r in rows) else 0)
