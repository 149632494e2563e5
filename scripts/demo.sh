#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The demo: mesh a built-in example shape, check it, map it onto the unit ball (with flip
# repair, report, distortion histograms and a morphing sequence), fit the B-spline volume of the
# inverse map and check it with an isoparametric Poisson solve, convert the mesh.
# Usage: scripts/demo.sh BALLMAP_EXE OUT_DIR
set -euo pipefail
exe=$1 out=$2
mkdir -p "$out"
echo "== ballmap make-example peanut (two lobes and a waist, an implicit shape meshed with CGAL Mesh_3)"
"$exe" make-example peanut -o "$out/peanut.mesh"
echo "== ballmap check"
"$exe" check "$out/peanut.mesh"
echo "== ballmap map: sphere map, harmonic map, OMT, centroids, flip repair"
"$exe" map "$out/peanut.mesh" -o "$out/peanut-ball.vtu" --report "$out/peanut-report.json" \
  --svg "$out" --morph 8
echo "== ballmap fit: seven-patch B-spline volume of the inverse map, iga-check, G+Smo / MFEM / ParaView"
"$exe" fit "$out/peanut-ball.vtu" -o "$out/peanut-spline.xml" --elements 4 --mfem "$out/peanut-spline-mfem.mesh" \
  --vts "$out/peanut-spline/peanut-spline.pvd" --report "$out/peanut-fit.json" --iga-check 3
echo "== ballmap convert to .vtu and .msh"
"$exe" convert "$out/peanut.mesh" "$out/peanut.vtu"
"$exe" convert "$out/peanut.mesh" "$out/peanut.msh"
echo
echo "demo outputs in $out/: the ball mesh peanut-ball.vtu (open it in ParaView; point data"
echo "'source' is the solid), peanut-report.json, distortion.svg (harmonic vs OMT), the"
echo "morphing sequence peanut-ball-morph/peanut-ball.pvd, the spline peanut-spline.xml (G+Smo),"
echo "peanut-spline-mfem.mesh (MFEM), peanut-spline/peanut-spline.pvd (ParaView: detJ, scaled_jacobian, error),"
echo "peanut-fit.json, and the converted meshes:"
ls -l "$out"
