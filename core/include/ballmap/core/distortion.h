// SPDX-License-Identifier: GPL-3.0-or-later
// Distortion of a map of a tet mesh (§5.4): per tet the log of the volume ratio and per
// dihedral angle the log of the angle ratio, with their summary statistics.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

struct DistributionStats {
  double mean = 0, std = 0, p5 = 0, p50 = 0, p95 = 0, min = 0, max = 0;
  long count = 0;
};

// Statistics of the values (empty input: all zero): population standard deviation,
// percentiles by linear interpolation between order statistics (numpy's default).
DistributionStats describe(std::vector<double> values);

// Per tet log(vol(image) / vol(source)) (§5.4), given source_volumes = tet_volumes(source);
// NaN where the image tet is not positively oriented (exact predicate) or the source tet has
// no positive volume. #T vector.
Eigen::VectorXd log_volume_ratios(const TetMesh& source, const Eigen::VectorXd& source_volumes,
                                  const RowMatrixX3d& image);

struct MapDistortion {
  Eigen::VectorXd log_volume_ratio;  // #T: log(vol(image) / vol(source)); NaN for inverted tets
  std::vector<double> log_angle_ratio;  // 6 per non-inverted tet: log(angle(image) / angle(source))
  std::vector<char> inverted;           // #T: image orientation non-positive (exact predicate)
  int inverted_tets = 0;
  DistributionStats volume, angle;      // over the non-inverted tets
};

// Distortion of the map source.V -> image (same tets). The source should be normalized to
// volume 4π/3 so that a volume-preserving map onto the unit ball has log ratios near 0.
// source: positively oriented tets; image: #V by 3. Throws std::invalid_argument if image
// has another row count or a source tet has non-positive volume.
MapDistortion map_distortion(const TetMesh& source, const RowMatrixX3d& image);

}  // namespace ballmap
