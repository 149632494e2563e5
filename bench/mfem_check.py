#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
# MFEM reads the MFEM NURBS files ballmap writes for real models as the splines ballmap fitted: for
# each input, tests/mfem's ballmap_mfem_check (built where MFEM is found, see tests/mfem) compares
# the MFEM file with the G+Smo XML of the same fit at >= 1000 points per patch (max distance <= 1e-10
# of the diagonal) and takes det J in MFEM at level 0 and after --refinements uniform refinements.
# An INPUT is a directory `ballmap run` wrote (spline.xml, spline-mfem.mesh), a ball mesh .vtu
# (`ballmap map` output; fitted here with `ballmap fit`) or a tet mesh (mapped and fitted here).
# Writes OUT_DIR/mfem_check.jsonl (one checker result per model, with the fit's wall time) and
# prints a table; exit status 1 if a model fails. Usage:
#   mfem_check.py BALLMAP_EXE CHECK_EXE OUT_DIR INPUT... [--fit-args "--elements 8"] [--poisson]
import argparse
import json
import os
import shlex
import subprocess
import sys
import time

ap = argparse.ArgumentParser()
ap.add_argument("exe")
ap.add_argument("check")
ap.add_argument("out")
ap.add_argument("inputs", nargs="+")
ap.add_argument("--fit-args", default="", help="extra `ballmap fit` options for the inputs fitted here")
ap.add_argument("--refinements", type=int, default=2)
ap.add_argument("--poisson", action="store_true", help="also solve Poisson in MFEM at every level")
args = ap.parse_args()
os.makedirs(args.out, exist_ok=True)


def run(cmd):
    print("+", " ".join(shlex.quote(c) for c in cmd), flush=True)
    subprocess.run(cmd, check=True)


def spline_files(path):
    """The G+Smo XML and MFEM file of the input's fit, fitting it here if needed; the fit's seconds."""
    if os.path.isdir(path):
        return os.path.join(path, "spline.xml"), os.path.join(path, "spline-mfem.mesh"), None
    name = os.path.splitext(os.path.basename(path))[0]
    work = os.path.join(args.out, name)
    os.makedirs(work, exist_ok=True)
    ball = path
    if not path.endswith(".vtu"):
        ball = os.path.join(work, "ball.vtu")
        run([args.exe, "map", path, "-o", ball])
    xml, mfem = os.path.join(work, "spline.xml"), os.path.join(work, "spline-mfem.mesh")
    start = time.time()
    run([args.exe, "fit", ball, "-o", xml, "--mfem", mfem] + shlex.split(args.fit_args))
    return xml, mfem, time.time() - start


results = []
with open(os.path.join(args.out, "mfem_check.jsonl"), "a") as lines:
    for path in args.inputs:
        xml, mfem, fit_seconds = spline_files(path)
        cmd = [args.check, mfem, xml, "--refinements", str(args.refinements)] + (["--poisson"] if args.poisson else [])
        print("+", " ".join(cmd), flush=True)
        start = time.time()
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode not in (0, 3):
            sys.stderr.write(done.stderr)
            result = {"input": path, "ok": False, "error": done.stderr.strip()}
        else:
            result = json.loads(done.stdout)
            result["input"] = path
        result["fit_seconds"] = fit_seconds
        result["check_seconds"] = time.time() - start
        lines.write(json.dumps(result) + "\n")
        results.append(result)

print("\n| input | patches | max dist / diag | min det J per level | ok |\n|---|---|---|---|---|")
for r in results:
    levels = ", ".join("%.3g" % lv["min_det_J"] for lv in r.get("levels", []))
    print("| %s | %s | %s | %s | %s |" % (r["input"], r.get("patches", "-"),
                                         "%.2e" % r["max_distance_over_diagonal"] if "levels" in r else "-",
                                         levels or r.get("error", "-"), "yes" if r["ok"] else "NO"))
sys.exit(0 if all(r["ok"] for r in results) else 1)
