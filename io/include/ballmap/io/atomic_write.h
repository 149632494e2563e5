// SPDX-License-Identifier: GPL-3.0-or-later
// Atomic file output: write_atomically() hands a stream on a temporary file in the
// target's folder to a callback, then renames it over the target; on error no file is left.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace ballmap {

// Calls write(out) on a binary stream for "path.tmp-XXXX", flushes, checks the stream
// and renames it to path. Any exception from write() removes the temporary and rethrows.
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace ballmap
