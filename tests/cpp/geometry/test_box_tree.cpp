// BoxTree's queries against a full scan: overlapping, any_overlapping (early exit) and
// containing, on random boxes in 2D and 3D.
#include "mvltl/geometry/box_tree.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

using mvltl::geometry::Aabb;
using mvltl::geometry::BoxTree;
using mvltl::geometry::Point;

TEST_CASE("box tree: overlapping, any_overlapping and containing agree with a full scan", "[geometry][box_tree]") {
  for (int dim : {2, 3}) {
    std::mt19937 rng(static_cast<unsigned>(dim));
    std::uniform_real_distribution<double> at(0, 20), size(0.1, 3);
    auto random_box = [&] {
      Aabb b;
      for (int k = 0; k < dim; ++k) {
        b.min[k] = at(rng);
        b.max[k] = b.min[k] + size(rng);
      }
      return b;
    };
    std::vector<Aabb> boxes(2000);
    for (auto& b : boxes) b = random_box();
    const BoxTree tree(boxes, dim);
    auto overlaps = [&](const Aabb& a, const Aabb& b) {
      for (int k = 0; k < dim; ++k)
        if (a.max[k] < b.min[k] || a.min[k] > b.max[k]) return false;
      return true;
    };
    auto contains = [&](const Aabb& outer, const Aabb& inner) {
      for (int k = 0; k < dim; ++k)
        if (inner.min[k] < outer.min[k] || inner.max[k] > outer.max[k]) return false;
      return true;
    };
    for (int n = 0; n < 200; ++n) {
      Aabb q = random_box();
      if (n % 2) q.max = q.min + 0.2 * (q.max - q.min);  // small queries: some are contained
      std::vector<std::size_t> expect_overlap, expect_contain, got_overlap, got_contain;
      for (std::size_t i = 0; i < boxes.size(); ++i) {
        if (overlaps(boxes[i], q)) expect_overlap.push_back(i);
        if (contains(boxes[i], q)) expect_contain.push_back(i);
      }
      tree.overlapping(q, [&](std::size_t i) { got_overlap.push_back(i); });
      tree.containing(q, [&](std::size_t i) { got_contain.push_back(i); });
      std::sort(got_overlap.begin(), got_overlap.end());
      std::sort(got_contain.begin(), got_contain.end());
      CHECK(got_overlap == expect_overlap);
      CHECK(got_contain == expect_contain);
      // any_overlapping: stops at the first box it is asked to stop at, visits only overlapping boxes.
      std::size_t visits = 0;
      const bool none = tree.any_overlapping(q, [&](std::size_t i) {
        ++visits;
        CHECK(overlaps(boxes[i], q));
        return false;
      });
      CHECK_FALSE(none);
      CHECK(visits == expect_overlap.size());
      if (!expect_overlap.empty()) {
        visits = 0;
        CHECK(tree.any_overlapping(q, [&](std::size_t) { return ++visits == 1; }));
        CHECK(visits == 1);
      }
    }
  }
}
