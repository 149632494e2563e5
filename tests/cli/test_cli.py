#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
# The ballmap command line as a user meets it: exit codes (0 ok, 2 bad input, 1 internal, 3 did not
# converge), one-line messages on stderr naming the file, data on stdout, no partial output files.
# Usage: test_cli.py BALLMAP_EXE WORKDIR [SHARED_DATA_DIR]
import json
import os
import shutil
import subprocess
import sys

exe, work = sys.argv[1], sys.argv[2]
shared = sys.argv[3] if len(sys.argv) > 3 else None
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []
checks = 0


def run(*args):
    p = subprocess.run([exe, *args], capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def expect(cond, what):
    global checks
    checks += 1
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def kuhn_cube_mesh(path, n=2):
    """An n^3 grid of unit cubes, 6 positively oriented tets each, as Medit ASCII."""
    idx = lambda i, j, k: (k * (n + 1) + j) * (n + 1) + i
    pts = [(i, j, k) for k in range(n + 1) for j in range(n + 1) for i in range(n + 1)]
    tets = []
    for k in range(n):
        for j in range(n):
            for i in range(n):
                for p in [(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)]:
                    c = [i, j, k]
                    t = [idx(*c)]
                    for s in p:
                        c[s] += 1
                        t.append(idx(*c))
                    a, b, cc, d = (pts[v] for v in t)
                    u = [b[q] - a[q] for q in range(3)]
                    v = [cc[q] - a[q] for q in range(3)]
                    w = [d[q] - a[q] for q in range(3)]
                    det = (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
                           + u[2] * (v[0] * w[1] - v[1] * w[0]))
                    if det < 0:
                        t[1], t[2] = t[2], t[1]
                    tets.append(t)
    with open(path, "w") as f:
        f.write("MeshVersionFormatted 2\nDimension 3\nVertices\n%d\n" % len(pts))
        for p in pts:
            f.write("%d %d %d 0\n" % p)
        f.write("Tetrahedra\n%d\n" % len(tets))
        for t in tets:
            f.write("%d %d %d %d 0\n" % tuple(v + 1 for v in t))
        f.write("End\n")
    return len(pts), len(tets)


good = os.path.join(work, "cube.mesh")
nv, nt = kuhn_cube_mesh(good)

code, out, err = run("--version")
expect(code == 0 and out.startswith("ballmap "), "--version prints 'ballmap X' and exits 0")
code, out, err = run("--help")
expect(code == 0 and "check" in out and "convert" in out, "--help lists the subcommands")
for sub in ["check", "info", "convert", "make-example"]:
    code, out, err = run(sub, "--help")
    expect(code == 0 and "Usage" in out, sub + " --help works")
code, out, err = run()
expect(code == 2, "no subcommand is a usage error (exit 2)")
code, out, err = run("frobnicate")
expect(code == 2, "an unknown subcommand exits 2")

code, out, err = run("check", good)
expect(code == 0 and "vertices" in out and str(nt) in out, "check on a valid mesh prints the summary, exit 0")
code, out, err = run("info", "--json", good)
info = json.loads(out) if code == 0 else {}
expect(info.get("vertices") == nv and info.get("tets") == nt and abs(info.get("volume", 0) - 8) < 1e-12,
       "info --json gives the counts and the volume on stdout")
expect(info.get("boundary_triangles") == 48 and info.get("boundary_vertices") == 26, "info --json boundary counts")

missing = os.path.join(work, "does-not-exist.mesh")
code, out, err = run("check", missing)
expect(code == 2 and missing in err and len(err.strip().splitlines()) == 1 and out == "",
       "a missing file: one line on stderr naming it, exit 2")
unknown = os.path.join(work, "x.abc")
open(unknown, "w").write("hello\n")
code, out, err = run("check", unknown)
expect(code == 2 and "unknown mesh format" in err, "an unknown extension is named")

# Bad output: unknown writer format, unwritable folder; neither leaves a file behind.
bad_out = os.path.join(work, "out.xyz")
code, out, err = run("convert", good, bad_out)
expect(code == 2 and not os.path.exists(bad_out) and "cannot write format" in err, "convert to .xyz exits 2")
nodir = os.path.join(work, "no", "such", "dir", "out.vtu")
code, out, err = run("convert", good, nodir)
expect(code != 0 and not os.path.exists(os.path.dirname(nodir)), "convert into a missing folder fails cleanly")
leftovers = [f for f in os.listdir(work) if ".tmp-" in f]
expect(not leftovers, "no temporary files are left behind: %s" % leftovers)

# A broken mesh: the output file must not appear.
broken = os.path.join(work, "broken.mesh")
with open(good) as f:
    text = f.read()
open(broken, "w").write(text.replace("Tetrahedra\n%d\n" % nt, "Tetrahedra\n%d\n" % (nt + 5)))
target = os.path.join(work, "broken.vtu")
code, out, err = run("convert", broken, target)
expect(code == 2 and not os.path.exists(target), "convert of a truncated mesh exits 2 and writes nothing")

for ext in ["vtu", "msh", "mesh"]:
    dst = os.path.join(work, "cube-out." + ext)
    code, out, err = run("convert", good, dst)
    expect(code == 0 and os.path.exists(dst), "convert to ." + ext)
    code, out, err = run("info", "--json", dst)
    back = json.loads(out) if code == 0 else {}
    expect(back.get("vertices") == nv and back.get("tets") == nt, "." + ext + " reads back with the same counts")

code, out, err = run("make-example", "no-such-shape", "-o", os.path.join(work, "x.mesh"))
expect(code == 2 and "ball" in err and not os.path.exists(os.path.join(work, "x.mesh")),
       "an unknown example name lists the valid ones, exit 2")
code, out, err = run("make-example", "ball", "-o", os.path.join(work, "ball.mesh"), "--size", "-1")
expect(code == 2, "a negative --size is rejected")

# ballmap map / repair on the project's own example shape.
example = os.path.join(work, "ellipsoid.mesh")
code, out, err = run("make-example", "ellipsoid", "-o", example, "--size", "0.3")
expect(code == 0 and os.path.exists(example), "make-example ellipsoid")
ball = os.path.join(work, "ellipsoid-ball.vtu")
report = os.path.join(work, "ellipsoid-report.json")
code, out, err = run("map", example, "-o", ball, "--report", report, "--svg", os.path.join(work, "svg"), "--morph", "3")
rep = json.load(open(report)) if code == 0 and os.path.exists(report) else {}
expect(code == 0 and rep.get("omt", {}).get("converged") is True and rep.get("map", {}).get("inverted_tets") == 0
       and rep.get("map", {}).get("converged") is True and "did not converge" not in err,
       "map converges and leaves no inverted tet: %s" % err.strip()[-300:])
expect(all(k in rep for k in ["input", "sphere_map", "harmonic_map", "omt", "map"]) and "flipfix" in rep.get("map", {}),
       "the map report has every section")
expect(os.path.exists(os.path.join(work, "svg", "distortion.svg")), "map --svg writes the histograms")
expect(os.path.exists(os.path.join(work, "ellipsoid-ball-morph", "ellipsoid-ball.pvd")), "map --morph writes a .pvd")
expect("[omt" in err and out == "", "map reports progress on stderr, nothing on stdout")
repaired = os.path.join(work, "repaired.vtu")
code, out, err = run("repair", ball, "-o", repaired)
expect(code == 0 and os.path.exists(repaired), "repair of a ball mesh written by map")
plain = os.path.join(work, "cube-out.vtu")
code, out, err = run("repair", plain, "-o", os.path.join(work, "no.vtu"))
expect(code == 2 and "source" in err and not os.path.exists(os.path.join(work, "no.vtu")),
       "repair of a .vtu without the 'source' array exits 2")
for bad_args, what in [(["--morph", "1"], "--morph 1"), (["--sphere-method", "spin"], "an unknown sphere method"),
                       (["--tolerance", "0"], "a zero tolerance")]:
    target = os.path.join(work, "bad-map.vtu")
    code, out, err = run("map", example, "-o", target, *bad_args)
    expect(code == 2 and not os.path.exists(target), "map with %s exits 2 and writes nothing" % what)


# A valid input the method cannot map (OMT stopped after one Newton step): exit 3, one line saying
# what was reached, the report with converged false, no ball mesh (nor histograms) unless
# --keep-unconverged.
def not_converged_lines(err):
    return [l for l in err.splitlines() if l.startswith("ballmap: did not converge: ")]


stopped = os.path.join(work, "stopped-ball.vtu")
stopped_report = os.path.join(work, "stopped-report.json")
stopped_svg = os.path.join(work, "stopped-svg")
code, out, err = run("map", example, "-o", stopped, "--report", stopped_report, "--svg", stopped_svg,
                     "--max-iterations", "1")
srep = json.load(open(stopped_report)) if os.path.exists(stopped_report) else {}
somt, smap = srep.get("omt", {}), srep.get("map", {})
flip = smap.get("flipfix", {})
lines = not_converged_lines(err)
expect(code == 3 and len(lines) == 1 and example in lines[0] and "OMT stopped after 1 of 1 iterations" in lines[0]
       and "at max relative cell error %g (tolerance 1e-06), %d empty cells" % (somt.get("max_rel_cell_error", -1),
                                                                             somt.get("empty_cells", -1)) in lines[0]
       and "; flip repair not run" in lines[0] and not flip and " in input coordinates" in lines[0],
       "map that did not converge: exit 3 and one line with the iterations, the cell error and where, the repair "
       "not run: %d %s" % (code, err.strip()[-400:]))
expect(smap.get("converged") is False and somt.get("converged") is False and smap.get("not_converged", "-") in lines[0]
       and len((smap.get("not_converged_at") or {}).get("point", [])) == 3,
       "its report is written, with map.converged false, what was reached and where: %s" % smap.get("not_converged"))
expect(not os.path.exists(stopped) and not os.path.exists(stopped_svg), "a map that did not converge writes no ball mesh")
code, out, err = run("map", example, "-o", stopped, "--max-iterations", "1", "--no-repair", "--keep-unconverged")
lines = not_converged_lines(err)
expect(code == 3 and os.path.exists(stopped) and len(lines) == 1 and "flip repair" not in lines[0],
       "map --keep-unconverged writes the ball mesh and still exits 3 (with --no-repair only OMT is named): %s"
       % err.strip()[-300:])
stopped_run = os.path.join(work, "stopped-run")
code, out, err = run("run", example, "-o", stopped_run, "--elements", "2", "--iga-levels", "2", "--max-iterations", "1")
rrep = json.load(open(os.path.join(stopped_run, "report.json"))) if os.path.exists(
    os.path.join(stopped_run, "report.json")) else {}
expect(code == 3 and len(not_converged_lines(err)) == 1 and rrep.get("map", {}).get("converged") is False
       and "fit" not in rrep and sorted(os.listdir(stopped_run)) == ["report.json"],
       "run stops at a map that did not converge: exit 3, only the report: %s %s"
       % (os.listdir(stopped_run) if os.path.isdir(stopped_run) else None, err.strip()[-300:]))

# ballmap fit / iga-check / run: the spline volume of the inverse map, small so the test stays fast.
spline = os.path.join(work, "ellipsoid.xml")
fit_report = os.path.join(work, "fit.json")
code, out, err = run("fit", ball, "-o", spline, "--elements", "4", "--mfem",
                     os.path.join(work, "ellipsoid-mfem.mesh"), "--vts", os.path.join(work, "vts", "ellipsoid.pvd"),
                     "--json", os.path.join(work, "ellipsoid-spline.json"), "--vdb", os.path.join(work, "ellipsoid.vdb"),
                     "--report", fit_report)
fit = json.load(open(fit_report)).get("fit", {}) if os.path.exists(fit_report) else {}
expect(code == 0 and os.path.exists(spline) and fit.get("patches") == 7 and fit.get("nonpositive_jacobian_points") == 0
       and fit.get("min_det_j", 0) > 0 and fit.get("converged") is True, "fit writes a seven-patch spline with det J > 0: %s" % err.strip()[-300:])
cert = fit.get("jacobian_certificate") or {}
expect(cert.get("elements", 0) > 0 and cert.get("certified") == cert.get("elements") and cert.get("negative") == 0
       and 0 < cert.get("min_det_j_lower_bound", 0) <= fit.get("min_det_j", 0) and "det J certificate: positive proved" in err,
       "fit proves det J > 0 on every element, with a lower bound below the sampled minimum: %s" % cert)
# The scaled Jacobian: its minimum, first percentile and mean in order, and the minimum's place in
# the parameter cube of one of the seven patches.
worst = fit.get("min_scaled_jacobian_at") or {}
expect(0 < fit.get("min_scaled_jacobian", 0) <= fit.get("p1_scaled_jacobian", 0) <= fit.get("mean_scaled_jacobian", 0) <= 1
       and worst.get("patch") in range(7) and len(worst.get("uvw", [])) == 3 and all(0 <= t <= 1 for t in worst["uvw"])
       and "scaled Jacobian: mean" in err,
       "fit reports the scaled Jacobian's minimum, p1 and mean, and where the minimum is: %s" %
       {k: fit.get(k) for k in ["min_scaled_jacobian", "p1_scaled_jacobian", "mean_scaled_jacobian", "min_scaled_jacobian_at"]})
expect(all(os.path.exists(os.path.join(work, f)) for f in ["ellipsoid-mfem.mesh", "vts/ellipsoid.pvd",
                                                            "ellipsoid-spline.json", "ellipsoid.vdb"]),
       "fit --mfem --vts --json --vdb write their files")
# This ellipsoid has 353 vertices: the gap between its ball polyhedron and the sphere is ~3% of
# the volume, and the fit pulls the samples there radially onto the polyhedron.
expect(0 < fit.get("boundary_rms_error_rel", 1) < 0.01 and abs(fit.get("volume_error_rel", 1)) < 0.05,
       "the fitted ellipsoid's boundary is within 1%% and its volume within 5%%: %s" % {k: fit.get(k) for k in
                                                                         ["boundary_rms_error_rel", "volume_error_rel"]})
at = fit.get("boundary_max_error_at", {})
expect(1 <= at.get("patch", 0) <= 6 and at.get("side", "").startswith("back") and at.get("uvw", [0, 0, 0])[2] == 1
       and "boundary max error is at patch" in err,
       "fit names where the boundary max error is, on a shell's sphere side: %s" % at)
lines, rounds = fit.get("knot_lines") or {}, fit.get("refinement_max_errors_rel")
expect(len(lines.get("axes", [])) == 3 and lines.get("radial") == [0, 0.25, 0.5, 0.75, 1]
       and all(a[0] == 0 and a[-1] == 1 and len(a) >= 5 for a in lines["axes"])
       and isinstance(rounds, list) and all(e > 0.015 for e in rounds),
       "the report gives the knot lines (radial uniform) and the error that triggered each refinement: %s %s"
       % (lines, rounds))
# A boundary farther from the input surface than --max-boundary-error: did not converge, exit 3,
# the report says how far, no spline file.
far_report, far_spline = os.path.join(work, "fit-far.json"), os.path.join(work, "far.xml")
code, out, err = run("fit", ball, "-o", far_spline, "--elements", "4", "--max-boundary-error", "0.001",
                     "--report", far_report)
ffit = json.load(open(far_report)).get("fit", {}) if os.path.exists(far_report) else {}
lines = not_converged_lines(err)
expect(code == 3 and not os.path.exists(far_spline) and ffit.get("converged") is False
       and ffit.get("boundary_within") is False and fit.get("boundary_within") is True
       and ffit.get("boundary_max_error_rel") == fit.get("boundary_max_error_rel") > 0.001
       and len(lines) == 1 and "from the input surface (limit 0.001" in lines[0],
       "fit --max-boundary-error below the boundary's error: exit 3, no spline, the error named: %s" % err.strip()[-300:])
# A negative number where one >= 0 is wanted: exit 2, the option and the value named, nothing written.
neg_spline = os.path.join(work, "negative.xml")
code, out, err = run("fit", ball, "-o", neg_spline, "--max-boundary-error", "-0.5")
expect(code == 2 and not os.path.exists(neg_spline) and "--max-boundary-error: must be a number >= 0, got '-0.5'" in err
       and len(err) < 200, "fit --max-boundary-error -0.5: exit 2, the option and value named: %s" % err.strip()[-300:])
harmonic_report = os.path.join(work, "fit-harmonic.json")
code, out, err = run("fit", ball, "-o", os.path.join(work, "harmonic.xml"), "--elements", "4", "--map", "harmonic",
                     "--report", harmonic_report, "--knot-lines", fit_report)
hfit = json.load(open(harmonic_report)).get("fit", {}) if os.path.exists(harmonic_report) else {}
expect(code == 0 and hfit.get("map") == "harmonic" and hfit.get("boundary_rms_error_rel") != fit.get("boundary_rms_error_rel")
       and hfit.get("knot_lines") == fit.get("knot_lines") and hfit.get("control_points") == fit.get("control_points"),
       "fit --map harmonic --knot-lines fits the harmonic image on the OMT fit's knot lines: %s" % err.strip()[-200:])
# Its boundary max error (0.45%) is under the default --surface-above (0.015): no surface pass. With
# 0.002 the control points near the far elements pull the boundary onto the surface.
expect(fit.get("surface") is None, "no surface pass where the boundary is within --surface-above: %s" % fit.get("surface"))
surface_report = os.path.join(work, "fit-surface.json")
code, out, err = run("fit", ball, "-o", os.path.join(work, "surface.xml"), "--elements", "4", "--surface-above", "0.002",
                     "--report", surface_report)
sfit = json.load(open(surface_report)).get("fit", {}) if os.path.exists(surface_report) else {}
sblock = sfit.get("surface") or {}
expect(code == 0 and sblock.get("kept") is True and sfit.get("nonpositive_jacobian_points") == 0
       and sfit.get("boundary_max_error_rel", 1) == sblock.get("boundary_max_error_rel_tried")
       and sfit.get("boundary_max_error_rel", 1) < fit.get("boundary_max_error_rel", 0)
       and sfit.get("boundary_rms_error_rel", 1) < fit.get("boundary_rms_error_rel", 0) and "[fit         ] surface: kept" in err,
       "fit --surface-above 0.002 pulls the boundary closer to the surface with det J > 0: %s" % sblock)
bad_lines = os.path.join(work, "bad-lines.json")
open(bad_lines, "w").write(json.dumps({"fit": {"knot_lines": {"axes": [[0, 1], [0, 0.7, 0.5, 1], [0, 1]], "radial": [0, 1]}}}))
code, out, err = run("fit", ball, "-o", os.path.join(work, "bad-lines.xml"), "--knot-lines", bad_lines)
expect(code == 2 and bad_lines in err and "increase" in err and not os.path.exists(os.path.join(work, "bad-lines.xml")),
       "fit --knot-lines with decreasing lines exits 2 naming the file: %s" % err.strip()[-200:])
iga_report = os.path.join(work, "iga.json")
code, out, err = run("iga-check", spline, "--levels", "2", "--report", iga_report)
iga = json.load(open(iga_report)).get("iga_check", {}) if os.path.exists(iga_report) else {}
expect(code == 0 and len(iga.get("l2_errors", [])) == 2 and iga["l2_errors"][1] < iga["l2_errors"][0],
       "iga-check refines and the L2 error falls: %s" % err.strip()[-300:])
expect(iga.get("solvers") == ["cholmod", "cholmod"] and len(iga.get("cg_iterations", [])) == 2,
       "the iga report names each level's solver: %s" % iga.get("solvers"))
code, out, err = run("iga-check", spline, "--levels", "6")
expect(code == 2 and "levels would solve for about" in err, "iga-check refuses a finest level too large for memory: %s" % err.strip()[-200:])
code, out, err = run("iga-check", example, "--levels", "2")
expect(code == 2 and example in err, "iga-check of a file that is not G+Smo XML exits 2 naming it")
code, out, err = run("fit", plain, "-o", os.path.join(work, "no.xml"))
expect(code == 2 and not os.path.exists(os.path.join(work, "no.xml")), "fit of a .vtu without 'source' exits 2")
rundir = os.path.join(work, "run")
code, out, err = run("run", example, "-o", rundir, "--elements", "2", "--iga-levels", "2")
rep = json.load(open(os.path.join(rundir, "report.json"))) if os.path.exists(os.path.join(rundir, "report.json")) else {}
expect(code == 0 and all(k in rep for k in ["omt", "map", "fit", "iga_check"]) and rep["map"].get("converged") is True
       and rep["fit"].get("converged") is True and
       all(os.path.exists(os.path.join(rundir, f)) for f in ["ball.vtu", "spline.xml", "spline-mfem.mesh", "spline.pvd",
                                                            "distortion.svg"]),
       "run writes ball.vtu, spline.xml, spline-mfem.mesh, spline.pvd, the histograms and one report: %s"
       % err.strip()[-300:])

if shared and os.path.isdir(os.path.join(shared, "bad")):
    for name in sorted(os.listdir(os.path.join(shared, "bad"))):
        if name == "FAULTS.txt":
            continue
        path = os.path.join(shared, "bad", name)
        code, out, err = run("check", path)
        lines = err.strip().splitlines()
        expect(code == 2 and len(lines) == 1 and path in lines[0] and out == "",
               "bad/%s: exit 2 with one line naming the file (got %d: %s)" % (name, code, err.strip()[:200]))
else:
    print("skipping the ../shared/data/bad checks: ../shared/data not found")

print("%d passed, %d failed" % (checks - len(failures), len(failures)))
sys.exit(1 if failures else 0)
