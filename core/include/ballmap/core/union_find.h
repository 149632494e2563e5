// SPDX-License-Identifier: GPL-3.0-or-later
// UnionFind: disjoint sets over 0..n-1 with path halving and union by size, for
// connected components of meshes, boundaries and vertex links.
#pragma once

#include <numeric>
#include <utility>
#include <vector>

namespace ballmap {

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n), size_(n, 1), components_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // Joins the sets of a and b; returns false if they were already one set.
  bool unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    --components_;
    return true;
  }
  int components() const { return components_; }

 private:
  std::vector<int> parent_, size_;
  int components_;
};

}  // namespace ballmap
