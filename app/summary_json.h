// SPDX-License-Identifier: GPL-3.0-or-later
// MeshSummary as JSON (for `ballmap info --json`) and as the short text summary that
// `ballmap check` and `ballmap info` print.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "ballmap/core/summary.h"

namespace ballmap::app {

nlohmann::json summary_to_json(const MeshSummary& s);
std::string summary_to_text(const MeshSummary& s);

}  // namespace ballmap::app
