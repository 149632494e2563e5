// SPDX-License-Identifier: GPL-3.0-or-later
// Volumetric morphing (§5.2, Figs. 10–11): .vtu frames interpolating linearly from a solid to
// its ball image, with a ParaView .pvd collection that plays them as a time series.
#pragma once

#include <string>
#include <vector>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

struct MorphSequence {
  std::string collection;           // dir/base_name.pvd
  std::vector<std::string> frames;  // dir/base_name_0000.vtu ...
};

// Writes `frames` meshes with the tets of `source` and vertices (1 - t)·source.V + t·ball at
// t = k / (frames - 1), k = 0 .. frames - 1 (t = 0: the source in its own coordinates, t = 1:
// the ball image), each with the cell data "log_volume_ratio" = log(vol(frame) / vol(source))
// per tet (NaN where the frame's or the source's tet is not positively oriented, exact
// predicate), and the collection dir/base_name.pvd listing them with timestep t. Creates
// dir if needed; every file is written atomically. ball: #V by 3.
// Throws std::invalid_argument if frames < 2, base_name is empty or ball has another row
// count than source.V; std::runtime_error on I/O failure.
MorphSequence write_morph_sequence(const std::string& dir, const std::string& base_name, const TetMesh& source,
                                   const RowMatrixX3d& ball, int frames);

}  // namespace ballmap
