// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/io/gismo_xml.h"

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <vector>

#include "ballmap/core/error.h"
#include "ballmap/io/text_reader.h"
#include "xml_scan.h"

namespace ballmap {

namespace {

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace

void write_gismo_xml(const std::string& path, const Multipatch& mp) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<xml>\n";
  const int np = static_cast<int>(mp.patches.size());
  for (int p = 0; p < np; ++p) {
    const TensorVolume& V = mp.patches[p];
    out << " <Geometry type=\"TensorBSpline3\" id=\"" << p << "\">\n  <Basis type=\"TensorBSplineBasis3\">\n";
    for (int d = 0; d < 3; ++d) {
      out << "   <Basis type=\"BSplineBasis\" index=\"" << d << "\">\n    <KnotVector degree=\"" << V.bases[d].degree()
          << "\">";
      for (size_t i = 0; i < V.bases[d].knots().size(); ++i) out << (i ? " " : "") << number(V.bases[d].knots()[i]);
      out << "</KnotVector>\n   </Basis>\n";
    }
    out << "  </Basis>\n  <coefs geoDim=\"3\">\n";
    for (int r = 0; r < V.control.rows(); ++r)
      out << number(V.control(r, 0)) << " " << number(V.control(r, 1)) << " " << number(V.control(r, 2)) << "\n";
    out << "  </coefs>\n </Geometry>\n";
  }
  out << " <MultiPatch parDim=\"3\" id=\"" << np << "\">\n  <patches type=\"id_range\">0 " << np - 1 << "</patches>\n";
  if (!mp.interfaces.empty()) {
    out << "  <interfaces>\n";
    for (const Interface& f : mp.interfaces) {
      out << f.first.patch << " " << static_cast<int>(f.first.side) << " " << f.second.patch << " "
          << static_cast<int>(f.second.side);
      for (int m : f.direction_map) out << " " << m;
      for (bool o : f.same_orientation) out << " " << (o ? 1 : 0);
      out << "\n";
    }
    out << "  </interfaces>\n";
  }
  if (!mp.boundary.empty()) {
    out << "  <boundary>\n";
    for (const PatchSide& b : mp.boundary) out << b.patch << " " << static_cast<int>(b.side) << "\n";
    out << "  </boundary>\n";
  }
  out << " </MultiPatch>\n</xml>\n";
  std::ofstream file(path, std::ios::binary);
  file << out.str();
  if (!file.flush()) throw std::runtime_error(path + ": cannot write");
}

namespace {

using detail::XmlElement;

class Reader {
 public:
  explicit Reader(const std::string& path) : file_(path) {}

  [[noreturn]] void fail(const std::string& fault, const XmlElement* at = nullptr) const {
    throw InputError(file_.path(), at ? fault + " (line " + std::to_string(at->line) + ")" : fault);
  }

  std::string required_attribute(const XmlElement* n, const char* key) const {
    const std::string* v = n->attribute(key);
    if (!v) fail("<" + n->name + "> has no " + key + " attribute", n);
    return *v;
  }
  long integer(const std::string& s, const std::string& what, const XmlElement* at) const {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || errno) fail(what + " '" + s + "' is not an integer", at);
    return v;
  }

  // Whitespace-separated numbers of the element's text. The scanner keeps only the first
  // non-blank run, so a run not ending at an end tag (markup follows, or it is CDATA) is a
  // fault rather than numbers silently lost.
  template <class T>
  std::vector<T> numbers(const XmlElement* n, const std::string& what) const {
    if (n->text.find_first_not_of(" \t\r\n") != std::string_view::npos) {
      const std::string_view contents = file_.contents();
      if (!contents.substr(n->text.data() + n->text.size() - contents.data()).starts_with("</"))
        fail(what + ": markup inside the numbers", n);
    }
    std::istringstream in{std::string(n->text)};
    std::vector<T> v;
    std::string token;
    while (in >> token) {
      char* end = nullptr;
      if constexpr (std::is_floating_point_v<T>) {
        const double x = std::strtod(token.c_str(), &end);
        if (*end != '\0') fail(what + ": '" + token + "' is not a number", n);
        v.push_back(x);
      } else {
        v.push_back(static_cast<T>(integer(token, what, n)));
      }
    }
    return v;
  }

  static std::vector<const XmlElement*> children(const XmlElement* n, const std::string& tag) {
    std::vector<const XmlElement*> c;
    for (const XmlElement& k : n->children)
      if (k.name == tag) c.push_back(&k);
    return c;
  }
  const XmlElement* child(const XmlElement* n, const std::string& tag, const std::string& where) const {
    const auto c = children(n, tag);
    if (c.size() != 1)
      fail(where + ": expected one <" + tag + ">, found " + std::to_string(c.size()), n);
    return c[0];
  }

  TensorVolume geometry(const XmlElement* g, const std::string& where) const {
    const XmlElement* tb = child(g, "Basis", where);
    if (required_attribute(tb, "type") != "TensorBSplineBasis3")
      fail(where + ": basis type '" + required_attribute(tb, "type") + "', expected TensorBSplineBasis3", tb);
    std::array<std::optional<BSplineBasis>, 3> bases;
    for (const XmlElement* b : children(tb, "Basis")) {
      if (required_attribute(b, "type") != "BSplineBasis")
        fail(where + ": basis type '" + required_attribute(b, "type") + "', expected BSplineBasis", b);
      const long d = integer(required_attribute(b, "index"), where + ": basis index", b);
      if (d < 0 || d > 2 || bases[d]) fail(where + ": bad or repeated basis index " + std::to_string(d), b);
      const XmlElement* kv = child(b, "KnotVector", where + " direction " + std::to_string(d));
      const long p = integer(required_attribute(kv, "degree"), where + ": degree", kv);
      try {
        bases[d] = BSplineBasis(static_cast<int>(p), numbers<double>(kv, where + ": KnotVector"));
      } catch (const std::invalid_argument& e) {
        fail(where + " direction " + std::to_string(d) + ": " + e.what(), kv);
      }
    }
    for (int d = 0; d < 3; ++d)
      if (!bases[d]) fail(where + ": no basis of index " + std::to_string(d), tb);
    const XmlElement* c = child(g, "coefs", where);
    if (required_attribute(c, "geoDim") != "3") fail(where + ": coefs geoDim is not 3", c);
    const std::vector<double> x = numbers<double>(c, where + ": coefs");
    const long n = static_cast<long>(bases[0]->count()) * bases[1]->count() * bases[2]->count();
    if (static_cast<long>(x.size()) != 3 * n)
      fail(where + ": " + std::to_string(x.size()) + " coefficients, the basis needs 3 x " + std::to_string(n), c);
    Eigen::Matrix<double, Eigen::Dynamic, 3> P(n, 3);
    for (long r = 0; r < n; ++r) P.row(r) << x[3 * r], x[3 * r + 1], x[3 * r + 2];
    return TensorVolume({*bases[0], *bases[1], *bases[2]}, std::move(P));
  }

  Side side(long s, const std::string& what, const XmlElement* at) const {
    if (s < 1 || s > 6) fail(what + ": side " + std::to_string(s) + " is not 1..6", at);
    return static_cast<Side>(s);
  }

  Multipatch read() const {
    detail::XmlDocument doc;
    try {
      doc = detail::parse_xml(file_.path(), file_.contents());
    } catch (const InputError& e) {
      fail("not well-formed XML: " + e.fault());
    }
    const XmlElement* root = &doc.root;
    if (root->name != "xml") fail("root element is not <xml>", root);
    std::map<long, const XmlElement*> geometries;
    for (const XmlElement* g : children(root, "Geometry")) {
      const long id = integer(required_attribute(g, "id"), "Geometry id", g);
      if (!geometries.emplace(id, g).second) fail("two Geometry elements with id " + std::to_string(id), g);
    }
    const auto mps = children(root, "MultiPatch");
    if (mps.size() != 1) fail("expected one <MultiPatch>, found " + std::to_string(mps.size()), root);
    const XmlElement* mpn = mps[0];
    if (required_attribute(mpn, "parDim") != "3") fail("MultiPatch parDim is not 3", mpn);
    const XmlElement* pl = child(mpn, "patches", "MultiPatch");
    const std::string type = required_attribute(pl, "type");
    std::vector<long> ids = numbers<long>(pl, "patches");
    if (type == "id_range") {
      if (ids.size() != 2 || ids[1] < ids[0]) fail("patches id_range is not 'first last'", pl);
      const long a = ids[0], b = ids[1];
      ids.clear();
      for (long i = a; i <= b; ++i) ids.push_back(i);
    } else if (type != "id_index") {
      fail("patches type '" + type + "', expected id_range or id_index", pl);
    }
    Multipatch mp;
    std::map<long, int> position;
    for (long id : ids) {
      const auto it = geometries.find(id);
      if (it == geometries.end()) fail("MultiPatch names patch id " + std::to_string(id) + ", no such Geometry", pl);
      if (required_attribute(it->second, "type") != "TensorBSpline3")
        fail("Geometry " + std::to_string(id) + " is not a TensorBSpline3", it->second);
      if (!position.emplace(id, static_cast<int>(mp.patches.size())).second)
        fail("MultiPatch lists patch id " + std::to_string(id) + " twice", pl);
      mp.patches.push_back(geometry(it->second, "Geometry " + std::to_string(id)));
    }
    const auto patch = [&](long id, const std::string& what, const XmlElement* at) {
      const auto it = position.find(id);
      if (it == position.end()) fail(what + " names patch id " + std::to_string(id) + ", not in the MultiPatch", at);
      return it->second;
    };
    for (const XmlElement* in : children(mpn, "interfaces")) {
      const std::vector<long> v = numbers<long>(in, "interfaces");
      if (v.size() % 10 != 0)
        fail("interfaces: " + std::to_string(v.size()) + " integers, expected groups of 10 (patch side patch side, "
             "3 direction map entries, 3 orientation flags)", in);
      for (size_t i = 0; i < v.size(); i += 10) {
        const std::string what = "interface " + std::to_string(i / 10 + 1);
        Interface f{{patch(v[i], what, in), side(v[i + 1], what, in)}, {patch(v[i + 2], what, in), side(v[i + 3], what, in)}};
        std::array<bool, 3> used{};
        for (int d = 0; d < 3; ++d) {
          const long m = v[i + 4 + d], o = v[i + 7 + d];
          if (m < 0 || m > 2 || used[m]) fail(what + ": direction map is not a permutation of 0 1 2", in);
          if (o != 0 && o != 1) fail(what + ": orientation flag " + std::to_string(o) + " is not 0 or 1", in);
          used[m] = true;
          f.direction_map[d] = static_cast<int>(m);
          f.same_orientation[d] = o == 1;
        }
        mp.interfaces.push_back(f);
      }
    }
    for (const XmlElement* bn : children(mpn, "boundary")) {
      const std::vector<long> v = numbers<long>(bn, "boundary");
      if (v.size() % 2 != 0) fail("boundary: odd number of integers, expected 'patch side' pairs", bn);
      for (size_t i = 0; i < v.size(); i += 2)
        mp.boundary.push_back({patch(v[i], "boundary", bn), side(v[i + 1], "boundary", bn)});
    }
    return mp;
  }

 private:
  TextReader file_;  // the whole file; the document's text views point into it
};

}  // namespace

Multipatch read_gismo_xml(const std::string& path) { return Reader(path).read(); }

}  // namespace ballmap
