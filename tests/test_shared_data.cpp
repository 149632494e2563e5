// SPDX-License-Identifier: GPL-3.0-or-later
// The real models of ../shared/data: every tet mesh passes the checks, and every file
// in bad/ is rejected with its own fault named (FAULTS.txt). Skips when data is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "ballmap/core/check.h"
#include "ballmap/core/error.h"
#include "ballmap/io/mesh_io.h"

using namespace ballmap;
namespace fs = std::filesystem;

namespace {

const fs::path kData = BALLMAP_SHARED_DATA;

std::string fault_of(const fs::path& path) {
  try {
    MeshFile f = read_mesh(path.string());
    check_mesh(f.mesh, path.string(), CheckOptions{f.index_base});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << "message does not name the file";
    return e.fault();
  }
  return "";
}

}  // namespace

TEST(SharedData, EveryTetMeshPasses) {
  if (!fs::is_directory(kData / "tets")) GTEST_SKIP() << "../shared/data not found beside the clone: " << kData;
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(kData / "tets")) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".mesh" && ext != ".ele") continue;
    SCOPED_TRACE(entry.path().string());
    MeshFile f = read_mesh(entry.path().string());
    const int tets = f.mesh.num_tets();
    const CheckResult r = check_mesh(f.mesh, entry.path().string(), CheckOptions{f.index_base});
    EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
    EXPECT_EQ(f.mesh.num_tets(), tets);
    ++checked;
  }
  EXPECT_GE(checked, 19);
}

TEST(SharedData, EveryBadFileIsRejectedWithItsFault) {
  if (!fs::is_directory(kData / "bad")) GTEST_SKIP() << "../shared/data not found beside the clone: " << kData;
  // FAULTS.txt: file -> the words our message must contain for that fault.
  const std::map<std::string, std::vector<std::string>> expected = {
      {"empty.mesh", {"empty"}},
      {"garbage.mesh", {"not a Medit mesh"}},
      {"hollow.mesh", {"2 separate surfaces"}},
      {"index_out_of_range.mesh", {"refers to vertex", "out of range"}},
      {"inverted_tets.mesh", {"5 of", "negatively oriented"}},
      {"nan_coordinate.mesh", {"non-finite coordinate"}},
      {"repeated_vertex_in_tet.mesh", {"twice"}},
      {"torus.mesh", {"genus 1"}},
      {"truncated.mesh", {"Tetrahedra"}},
      {"twoballs.mesh", {"2 connected components"}},
  };
  int files = 0;
  for (const auto& entry : fs::directory_iterator(kData / "bad")) {
    if (entry.path().filename() == "FAULTS.txt") continue;
    ++files;
    const std::string name = entry.path().filename().string();
    const std::string fault = fault_of(entry.path());
    ASSERT_FALSE(fault.empty()) << name << " was accepted";
    const auto it = expected.find(name);
    ASSERT_NE(it, expected.end()) << "no expectation for " << name << " (fault: " << fault << ")";
    for (const std::string& word : it->second)
      EXPECT_NE(fault.find(word), std::string::npos) << name << ": '" << fault << "' lacks '" << word << "'";
  }
  EXPECT_EQ(files, static_cast<int>(expected.size()));
}
