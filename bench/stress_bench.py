#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
# `make bench-stress`: meshes the stress shapes with thin parts (`ballmap make-example`) at their S and L
# sizes and maps each with every sphere method given (`ballmap map --sphere-method M`), then writes
# OUT_DIR/stress.jsonl (one line per run) and OUT_DIR/stress.md: a table per method and the methods side
# by side, so the table says how far the aspect ratio goes before the map degrades.
# Usage: stress_bench.py BALLMAP_EXE OUT_DIR [--methods progressive,conformal] [--sizes S,L] [--shapes a,b]
# [--timeout 900] [--models GLOB]  (GLOB: real tet meshes mapped as they are, beside the shapes)
import argparse
import glob
import json
import os
import platform
import re
import subprocess
import sys
import time

# name: (aspect ratio of the thin parts, as examples/shapes.cpp defines them; S size, the shape's default;
# L size, about 20k vertices). Sizes are the mean edge length in the thinnest part.
SHAPES = {
    "arms4": ("4", 0.08, 0.03),
    "arms8": ("8", 0.08, 0.032),
    "arms16": ("16", 0.08, 0.036),
    "arms32": ("32", 0.08, 0.043),
    "tool": ("30", 0.03, 0.012),
    "hand": ("5.3–10.4", 0.045, 0.018),
}

ap = argparse.ArgumentParser()
ap.add_argument("exe")
ap.add_argument("out")
ap.add_argument("--methods", default="conformal", help="comma-separated --sphere-method values")
ap.add_argument("--sizes", default="S,L", help="S (default sizes, 1k–5k vertices), L (~20k vertices) or both")
ap.add_argument("--shapes", default=",".join(SHAPES), help="comma-separated stress shapes")
ap.add_argument("--timeout", type=float, default=900, help="seconds per ballmap map run")
ap.add_argument("--fit", action="store_true", help="also fit a spline (`ballmap fit`, defaults) to each map of the "
                "first method: time, validity, boundary error and scaled Jacobian")
ap.add_argument("--fit-timeout", type=float, default=1800, help="seconds per ballmap fit run")
ap.add_argument("--models", default="", help="also map these tet meshes as they are (a glob, e.g. "
                "../shared/data/tets/*_L.mesh): the methods side by side on real models")
args = ap.parse_args()

methods = [m for m in args.methods.split(",") if m]
sizes = [s for s in args.sizes.split(",") if s]
shapes = [s for s in args.shapes.split(",") if s]
for s in sizes:
    if s not in ("S", "L"):
        sys.exit("--sizes takes S and L, not %r" % s)
for s in shapes:
    if s not in SHAPES:
        sys.exit("unknown stress shape %r (known: %s)" % (s, ", ".join(SHAPES)))
os.makedirs(args.out, exist_ok=True)
work = os.path.join(args.out, "stress")
os.makedirs(work, exist_ok=True)

EXIT = {0: "ok", 1: "internal error (1)", 2: "bad input (2)", 3: "not converged (3)"}


def run(cmd, log_path, timeout=None):
    """Runs cmd with stderr to log_path; returns (status text, exit code or None, wall seconds)."""
    t0 = time.perf_counter()
    with open(log_path, "w") as log:
        try:
            code = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=log, timeout=timeout).returncode
        except subprocess.TimeoutExpired:
            return "timeout (%.0f s)" % timeout, None, time.perf_counter() - t0
    wall = time.perf_counter() - t0
    status = EXIT.get(code, "signal %d" % -code if code < 0 else "exit %d" % code)
    return status, code, wall


def get(r, *keys):
    """The report's value at keys, or None where the report (or that field) is missing."""
    x = r.get("report")
    for k in keys:
        if not isinstance(x, dict) or k not in x:
            return None
        x = x[k]
    return x


def inputs():
    """(shape, size name, size, aspect, mesh path, vertices, tets, meshing seconds) per mesh to map."""
    for shape in shapes:
        aspect, s_size, l_size = SHAPES[shape]
        for size_name in sizes:
            size = s_size if size_name == "S" else l_size
            tag = "%s_%s" % (shape, size_name)
            mesh = os.path.join(work, tag + ".mesh")
            status, code, mesh_seconds = run([args.exe, "make-example", shape, "-o", mesh, "--size", repr(size)],
                                             os.path.join(work, tag + "-mesh.log"))
            if code != 0:
                print("%s: make-example failed: %s" % (tag, status))
                sys.exit(1)
            made = re.search(r"(\d+) vertices, (\d+) tets", open(os.path.join(work, tag + "-mesh.log")).read())
            vertices, tets = (int(made.group(1)), int(made.group(2))) if made else (None, None)
            yield shape, size_name, size, aspect, mesh, vertices, tets, mesh_seconds
    for mesh in sorted(glob.glob(args.models)) if args.models else []:
        name = os.path.basename(mesh)[: -len(".mesh")]
        shape, _, size_name = name.rpartition("_")
        yield shape or name, size_name, None, "–", mesh, None, None, 0.0


rows = []
with open(os.path.join(args.out, "stress.jsonl"), "w") as lines:
    for shape, size_name, size, aspect, mesh, vertices, tets, mesh_seconds in inputs():
        tag = "%s_%s" % (shape, size_name)
        for method in methods:
            run_tag = "%s-%s" % (tag, method)
            report = os.path.join(work, run_tag + ".json")
            if os.path.exists(report):
                os.remove(report)  # a report left by an earlier run must not stand for this one
            status, code, wall = run([args.exe, "map", mesh, "-o", os.path.join(work, run_tag + ".vtu"),
                                      "--report", report, "--sphere-method", method],
                                     os.path.join(work, run_tag + ".log"), args.timeout)
            r = {"shape": shape, "size_name": size_name, "size": size, "aspect": aspect, "method": method,
                 "vertices": vertices, "tets": tets, "mesh_seconds": mesh_seconds, "status": status,
                 "exit_code": code, "wall_seconds": wall}
            if os.path.exists(report):
                r["report"] = json.load(open(report))
                r["vertices"] = r["vertices"] or get(r, "input", "vertices")
                r["tets"] = r["tets"] or get(r, "input", "tets")
            else:
                r["log_tail"] = open(os.path.join(work, run_tag + ".log")).read().strip()[-300:]
            if args.fit and method == methods[0] and code == 0:
                fit_report = os.path.join(work, run_tag + "-fit.json")
                if os.path.exists(fit_report):
                    os.remove(fit_report)
                r["fit_status"], r["fit_exit_code"], r["fit_wall_seconds"] = run(
                    [args.exe, "fit", os.path.join(work, run_tag + ".vtu"), "-o", os.path.join(work, run_tag + ".xml"),
                     "--report", fit_report], os.path.join(work, run_tag + "-fit.log"), args.fit_timeout)
                if os.path.exists(fit_report):
                    r["fit_report"] = json.load(open(fit_report)).get("fit")
                print("%s %s fit: %s, %.1f s" % (tag, method, r["fit_status"], r["fit_wall_seconds"]))
            lines.write(json.dumps(r) + "\n")
            lines.flush()
            rows.append(r)
            omt = r.get("report", {}).get("omt", {})
            print("%s %s: %s, %.1f s, OMT %s iterations, max rel error %s" % (
                tag, method, status, wall, omt.get("newton_iterations", "–"), omt.get("max_rel_cell_error", "–")))


def fmt(x, spec):
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return spec % x


def angle_std(r):
    d = get(r, "map", "angle_distortion")
    return d.get("std") if isinstance(d, dict) else None


def map_converged(r):
    """The report's own verdict (map.converged) where it has one, else OMT converged and nothing left
    inverted or folded by the repair."""
    c = get(r, "map", "converged")
    if c is not None:
        return c
    omt = get(r, "omt", "converged")
    if omt is None:
        return None
    f = get(r, "map", "flipfix") or {}
    return bool(omt) and f.get("inverted_tets_after", 0) == 0 and f.get("folded_triangles_after", 0) == 0


md = ["Machine: %s, %d cores (%s). Stress shapes of `ballmap make-example` (examples/shapes.cpp): `armsN` a "
      "ball of radius 1 with five arms of radius 0.1 reaching N radii beyond it, `tool` a handle with a shaft "
      "30 radii long, `hand` a palm with four fingers and a thumb. Aspect ratio: the thin part's length from "
      "the body's surface to its tip over its radius. Size: the mean edge length in the thinnest part (S the "
      "default, L about 20k vertices). `ballmap map` timeout %.0f s." % (
          platform.node(), os.cpu_count(), platform.processor() or platform.machine(), args.timeout),
      ""]
for method in methods:
    md += ["### --sphere-method %s" % method, "",
           "| shape | size | aspect | V | T | exit status | map converged | OMT converged | OMT iters | max rel err "
           "| empty cells | inverted after repair | folded after repair | OMT s | map s (wall) | p95 \\|log vol\\| "
           "| angle std |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["method"] != method:
            continue
        f = get(r, "map", "flipfix") or {}
        md.append("| %s | %s %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.1f | %s | %s |" % (
            r["shape"], r["size_name"], fmt(r["size"], "%.3g"), r["aspect"], fmt(r["vertices"], "%d"), fmt(r["tets"], "%d"),
            r["status"], fmt(map_converged(r), "%s"), fmt(get(r, "omt", "converged"), "%s"),
            fmt(get(r, "omt", "newton_iterations"), "%d"), fmt(get(r, "omt", "max_rel_cell_error"), "%.1e"),
            fmt(get(r, "omt", "empty_cells"), "%d"), fmt(f.get("inverted_tets_after"), "%d"),
            fmt(f.get("folded_triangles_after"), "%d"), fmt(get(r, "omt", "seconds"), "%.2f"), r["wall_seconds"],
            fmt(get(r, "map", "p95_abs_log_volume_ratio"), "%.3f"), fmt(angle_std(r), "%.3f")))
    md.append("")
    for r in rows:  # the runs that left no report: what their last line on stderr said
        if r["method"] == method and "report" not in r:
            last = r["log_tail"].splitlines()[-1] if r["log_tail"] else ""
            md.append("- %s %s: %s%s" % (r["shape"], r["size_name"], r["status"], ": " + last.replace("|", "/") if last else ""))
    md.append("")
if len(methods) > 1:
    head = "| shape | size | aspect | " + " | ".join(
        "%s: status | iters | max rel err | p95 \\|log vol\\| | angle std | map s" % m for m in methods) + " |"
    md += ["### Side by side", "", head, "|" + "---|" * (3 + 6 * len(methods))]
    by_key = {(r["shape"], r["size_name"], r["method"]): r for r in rows}
    for shape, size_name, aspect in dict.fromkeys((r["shape"], r["size_name"], r["aspect"]) for r in rows):
            cells = []
            for m in methods:
                r = by_key.get((shape, size_name, m))
                if r is None:
                    cells.append("– | – | – | – | – | –")
                    continue
                cells.append("%s | %s | %s | %s | %s | %.1f" % (
                    r["status"], fmt(get(r, "omt", "newton_iterations"), "%d"),
                    fmt(get(r, "omt", "max_rel_cell_error"), "%.1e"),
                    fmt(get(r, "map", "p95_abs_log_volume_ratio"), "%.3f"), fmt(angle_std(r), "%.3f"),
                    r["wall_seconds"]))
            md.append("| %s | %s | %s | %s |" % (shape, size_name, aspect, " | ".join(cells)))
    md.append("")
if args.fit:
    md += ["### Spline fit (`ballmap fit`, defaults) of the --sphere-method %s maps" % methods[0], "",
           "| shape | size | exit status | fit s (wall) | control points | local smoothing rounds | folds untangled "
           "| det J > 0 proved | boundary rms | boundary max | min scaled J | p1 scaled J |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "fit_status" not in r:
            continue
        f = r.get("fit_report") or {}
        md.append("| %s | %s | %s | %.1f | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["shape"], r["size_name"], r["fit_status"], r["fit_wall_seconds"], fmt(f.get("control_points"), "%d"),
            fmt(f.get("local_smoothing_rounds"), "%d"), fmt((f.get("untangle") or {}).get("nonpositive_before"), "%d"),
            fmt(f.get("converged"), "%s"), fmt(f.get("boundary_rms_error_rel"), "%.2e"),
            fmt(f.get("boundary_max_error_rel"), "%.2e"), fmt(f.get("min_scaled_jacobian"), "%.3f"),
            fmt(f.get("p1_scaled_jacobian"), "%.3f")))
    md.append("")
table = os.path.join(args.out, "stress.md")
open(table, "w").write("\n".join(md))
print("\n".join(md))
print("wrote %s and %s" % (os.path.join(args.out, "stress.jsonl"), table))
