#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The demo: mesh a built-in example shape, check it, convert it to every writable format.
# Usage: scripts/demo.sh BALLMAP_EXE OUT_DIR
set -euo pipefail
exe=$1 out=$2
mkdir -p "$out"
echo "== ballmap make-example starfish (an implicit shape with thin arms, CGAL Mesh_3)"
"$exe" make-example starfish -o "$out/starfish.mesh"
echo "== ballmap check"
"$exe" check "$out/starfish.mesh"
echo "== ballmap convert to .vtu and .msh"
"$exe" convert "$out/starfish.mesh" "$out/starfish.vtu"
"$exe" convert "$out/starfish.mesh" "$out/starfish.msh"
"$exe" info --json "$out/starfish.vtu" > "$out/starfish.json"
echo
echo "demo outputs in $out/:"
ls -l "$out"
