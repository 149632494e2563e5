#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
# `make bench-xl`: the shared bunny tetrahedralized to about 1M tets (../shared/data/make_xl.sh bunny 2e-6,
# TetGen) and mapped by `ballmap map` with the defaults; writes OUT_DIR/xl.md and OUT_DIR/xl.json with the
# wall time, the peak memory (max resident set of the map) and the verdict of the map's report.
# Usage: xl_bench.py BALLMAP_EXE SHARED_DATA_DIR OUT_DIR [--max-volume 2e-6] [--timeout 3600]
import argparse
import json
import os
import platform
import subprocess
import sys
import time

ap = argparse.ArgumentParser()
ap.add_argument("exe")
ap.add_argument("data")
ap.add_argument("out")
ap.add_argument("--max-volume", default="2e-6", help="TetGen's maximum tet volume (2e-6: ~920k tets)")
ap.add_argument("--timeout", type=float, default=3600, help="seconds for the map")
args = ap.parse_args()

make_xl = os.path.join(args.data, "make_xl.sh")
if not os.path.exists(make_xl):
    sys.exit("xl_bench: %s is missing (the shared data)" % make_xl)
os.makedirs(args.out, exist_ok=True)
mesh = os.path.join(args.out, "bunny_xl.mesh")
if not os.path.exists(mesh):
    subprocess.run(["bash", make_xl, "bunny", args.max_volume, mesh], check=True)

ball, report, log = (os.path.join(args.out, f) for f in ("bunny_xl-ball.vtu", "bunny_xl.json", "bunny_xl.log"))
# The map runs under a python of its own, which reports the peak resident memory of its one child (this
# process's children include TetGen).
measure = ("import resource, subprocess, sys\n"
           "code = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode\n"
           "print(code, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n")
t0 = time.perf_counter()
with open(log, "w") as err:
    try:
        out = subprocess.run([sys.executable, "-c", measure, args.exe, "map", mesh, "-o", ball, "--report", report],
                             stdout=subprocess.PIPE, stderr=err, timeout=args.timeout, text=True).stdout.split()
        code, peak_mib = int(out[0]), int(out[1]) / 1024
    except subprocess.TimeoutExpired:
        code, peak_mib = None, float("nan")
wall = time.perf_counter() - t0

r = json.load(open(report)) if os.path.exists(report) else {}
row = {
    "exit": code, "wall_s": wall, "peak_mib": peak_mib,
    "vertices": r.get("input", {}).get("vertices"), "tets": r.get("input", {}).get("tets"),
    "omt_iterations": r.get("omt", {}).get("newton_iterations"), "omt_s": r.get("omt", {}).get("seconds"),
    "omt_max_rel_error": r.get("omt", {}).get("max_rel_cell_error"), "converged": r.get("map", {}).get("converged"),
    "inverted_before_repair": r.get("map", {}).get("flipfix", {}).get("inverted_tets_before"),
    "inverted_after": r.get("map", {}).get("inverted_tets"),
    "folded_after": r.get("map", {}).get("flipfix", {}).get("folded_triangles_after"),
    "repair_s": r.get("map", {}).get("flipfix", {}).get("seconds"),
}
json.dump(row, open(os.path.join(args.out, "xl.json"), "w"), indent=1)
md = ["Machine: %s, %d cores (%s)." % (platform.node(), os.cpu_count(), platform.processor() or platform.machine()), "",
      "| model | V | T | exit | OMT iters | OMT max rel | OMT s | inverted before → after repair | folded after | repair s | wall s | peak MiB |",
      "|---|---|---|---|---|---|---|---|---|---|---|---|"]
fmt = lambda x, f="%s": "–" if x is None else f % x
md.append("| bunny XL | %s | %s | %s | %s | %s | %s | %s → %s | %s | %s | %.0f | %.0f |" % (
    fmt(row["vertices"]), fmt(row["tets"]), fmt(code), fmt(row["omt_iterations"]), fmt(row["omt_max_rel_error"], "%.1e"),
    fmt(row["omt_s"], "%.0f"), fmt(row["inverted_before_repair"]), fmt(row["inverted_after"]), fmt(row["folded_after"]),
    fmt(row["repair_s"], "%.0f"), wall, peak_mib))
open(os.path.join(args.out, "xl.md"), "w").write("\n".join(md) + "\n")
print("\n".join(md))
sys.exit(0 if code == 0 else 1)
