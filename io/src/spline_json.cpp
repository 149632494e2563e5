// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/io/spline_json.h"

#include <algorithm>
#include <array>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "ballmap/core/error.h"
#include "ballmap/io/atomic_write.h"
#include "ballmap/io/text_reader.h"

namespace ballmap {

using nlohmann::json;

namespace {

constexpr const char* kFormat = "ballmap-multipatch";
constexpr int kVersion = 1;

json patch_side(const PatchSide& s) { return {{"patch", s.patch}, {"side", static_cast<int>(s.side)}}; }

class JsonReader {
 public:
  explicit JsonReader(std::string path) : path_(std::move(path)) {}
  [[noreturn]] void fail(const std::string& fault) const { throw InputError(path_, fault); }

  const json& member(const json& object, const char* key, const std::string& where) const {
    if (!object.is_object()) fail(where + " is not an object");
    const auto it = object.find(key);
    if (it == object.end()) fail(where + " has no \"" + key + "\"");
    return *it;
  }
  const json& array(const json& object, const char* key, const std::string& where, std::optional<size_t> size = {}) const {
    const json& a = member(object, key, where);
    if (!a.is_array()) fail(where + ": \"" + key + "\" is not an array");
    if (size && a.size() != *size)
      fail(where + ": \"" + key + "\" has " + std::to_string(a.size()) + " entries, expected " + std::to_string(*size));
    return a;
  }
  double real(const json& v, const std::string& what) const {
    if (!v.is_number()) fail(what + " is not a number");
    return v.get<double>();
  }
  int integer(const json& v, const std::string& what) const {
    if (!v.is_number_integer()) fail(what + " is not an integer");
    return v.get<int>();
  }
  PatchSide patch_side(const json& v, const std::string& where) const {
    const int p = integer(member(v, "patch", where), where + " patch");
    const int s = integer(member(v, "side", where), where + " side");
    if (p < 0 || p >= num_patches_) fail(where + ": patch " + std::to_string(p) + " does not exist");
    if (s < 1 || s > 6) fail(where + ": side " + std::to_string(s) + " is not 1..6");
    return {p, static_cast<Side>(s)};
  }
  TensorVolume patch(const json& v, const std::string& where) const {
    const json& degrees = array(v, "degrees", where, 3);
    const json& knots = array(v, "knots", where, 3);
    std::array<std::optional<BSplineBasis>, 3> bases;
    for (int d = 0; d < 3; ++d) {
      const std::string what = where + " direction " + std::to_string(d);
      if (!knots[d].is_array()) fail(what + ": knots are not an array");
      std::vector<double> k;
      for (const json& t : knots[d]) k.push_back(real(t, what + " knot"));
      try {
        bases[d] = BSplineBasis(integer(degrees[d], what + " degree"), std::move(k));
      } catch (const std::invalid_argument& e) {
        fail(what + ": " + e.what());
      }
    }
    const size_t n = static_cast<size_t>(bases[0]->count()) * bases[1]->count() * bases[2]->count();
    const json& points = array(v, "control_points", where, n);
    Eigen::Matrix<double, Eigen::Dynamic, 3> P(static_cast<Eigen::Index>(n), 3);
    for (size_t r = 0; r < n; ++r) {
      const std::string what = where + " control point " + std::to_string(r);
      if (!points[r].is_array() || points[r].size() != 3) fail(what + " is not [x, y, z]");
      for (int c = 0; c < 3; ++c) P(static_cast<Eigen::Index>(r), c) = real(points[r][c], what);
    }
    return TensorVolume({*bases[0], *bases[1], *bases[2]}, std::move(P));
  }
  Interface interface(const json& v, const std::string& where) const {
    Interface f{patch_side(member(v, "first", where), where + " first"),
                patch_side(member(v, "second", where), where + " second"), {}, {}};
    const json& map = array(v, "direction_map", where, 3);
    const json& orientation = array(v, "same_orientation", where, 3);
    for (int d = 0; d < 3; ++d) {
      f.direction_map[d] = integer(map[d], where + " direction_map entry");
      if (!orientation[d].is_boolean()) fail(where + ": same_orientation entry is not true or false");
      f.same_orientation[d] = orientation[d].get<bool>();
    }
    std::array<int, 3> sorted = f.direction_map;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != std::array<int, 3>{0, 1, 2}) fail(where + ": direction_map is not a permutation of 0 1 2");
    return f;
  }
  void set_patches(int n) { num_patches_ = n; }

 private:
  std::string path_;
  int num_patches_ = 0;  // patch indices in interfaces and boundary are checked against this
};

}  // namespace

void write_spline_json(const std::string& path, const Multipatch& mp) {
  json patches = json::array();
  for (const TensorVolume& V : mp.patches) {
    json knots = json::array(), points = json::array();
    for (const BSplineBasis& b : V.bases) knots.push_back(b.knots());
    for (Eigen::Index r = 0; r < V.control.rows(); ++r) points.push_back({V.control(r, 0), V.control(r, 1), V.control(r, 2)});
    patches.push_back({{"degrees", {V.bases[0].degree(), V.bases[1].degree(), V.bases[2].degree()}},
                       {"knots", std::move(knots)},
                       {"control_points", std::move(points)}});
  }
  json interfaces = json::array(), boundary = json::array();
  for (const Interface& f : mp.interfaces)
    interfaces.push_back({{"first", patch_side(f.first)},
                          {"second", patch_side(f.second)},
                          {"direction_map", f.direction_map},
                          {"same_orientation", f.same_orientation}});
  for (const PatchSide& b : mp.boundary) boundary.push_back(patch_side(b));
  const json doc = {{"format", kFormat},           {"version", kVersion},     {"patches", std::move(patches)},
                    {"interfaces", std::move(interfaces)}, {"boundary", std::move(boundary)}};
  write_atomically(path, [&](std::ostream& out) { out << doc.dump() << "\n"; });
}

Multipatch read_spline_json(const std::string& path) {
  const TextReader file(path);
  JsonReader r(path);
  json doc;
  try {
    doc = json::parse(file.contents());
  } catch (const json::parse_error& e) {
    r.fail(std::string("not JSON: ") + e.what());
  }
  const json& format = r.member(doc, "format", "the document");
  if (!format.is_string() || format.get<std::string>() != kFormat) r.fail(std::string("format is not \"") + kFormat + "\"");
  if (r.integer(r.member(doc, "version", "the document"), "version") != kVersion)
    r.fail("version is not " + std::to_string(kVersion));
  Multipatch mp;
  const json& patches = r.array(doc, "patches", "the document");
  for (size_t p = 0; p < patches.size(); ++p) mp.patches.push_back(r.patch(patches[p], "patch " + std::to_string(p)));
  r.set_patches(static_cast<int>(mp.patches.size()));
  const json& interfaces = r.array(doc, "interfaces", "the document");
  for (size_t i = 0; i < interfaces.size(); ++i)
    mp.interfaces.push_back(r.interface(interfaces[i], "interface " + std::to_string(i)));
  const json& boundary = r.array(doc, "boundary", "the document");
  for (size_t b = 0; b < boundary.size(); ++b)
    mp.boundary.push_back(r.patch_side(boundary[b], "boundary entry " + std::to_string(b)));
  return mp;
}

}  // namespace ballmap
