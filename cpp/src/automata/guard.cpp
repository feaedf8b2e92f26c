#include "mvltl/automata/guard.hpp"

#include <algorithm>
#include <stdexcept>

#include "budget.hpp"
#include "mvltl/ltl/printer.hpp"

namespace mvltl::automata {
namespace {

bool cube_implies(Cube c, const std::vector<Cube>& g) {
  const Cube* split_on = nullptr;
  for (const Cube& d : g) {
    if (c.subset_of(d)) return true;
    const Cube meet{c.pos | d.pos, c.neg | d.neg};
    if (meet.consistent() && !split_on) split_on = &d;
  }
  if (!split_on) return false;  // no cube of g meets c: c has letters outside g
  // Some cube meets c without containing it: decide one of its free variables and recurse.
  const std::uint64_t free = (split_on->pos | split_on->neg) & ~(c.pos | c.neg);
  const std::uint64_t bit = free & (~free + 1);
  return cube_implies(Cube{c.pos | bit, c.neg}, g) && cube_implies(Cube{c.pos, c.neg | bit}, g);
}

// The single variable on which a and b clash, or 0 when they clash on none or several.
std::uint64_t single_clash(const Cube& a, const Cube& b) {
  const std::uint64_t clash = (a.pos & b.neg) | (a.neg & b.pos);
  return (clash && !(clash & (clash - 1))) ? clash : 0;
}

}  // namespace

Guard Guard::literal(int ap, bool positive) {
  if (ap < 0 || ap >= kMaxAps) throw std::invalid_argument("at most 64 atomic propositions are supported");
  Cube c;
  (positive ? c.pos : c.neg) = std::uint64_t{1} << ap;
  return from_cube(c);
}

Guard Guard::from_cube(Cube c) {
  Guard g;
  if (c.consistent()) g.cubes_.push_back(c);
  return g;
}

bool Guard::contains(Letter s) const {
  return std::any_of(cubes_.begin(), cubes_.end(), [&](const Cube& c) { return c.contains(s); });
}

int Guard::distance(Letter s) const {
  int best = kMaxAps + 1;
  for (const Cube& c : cubes_) best = std::min(best, c.distance(s));
  return best;
}

void Guard::normalize() {
  auto& v = cubes_;
  v.erase(std::remove_if(v.begin(), v.end(), [](const Cube& c) { return !c.consistent(); }), v.end());
  bool changed = true;
  while (changed) {
    changed = false;
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    // Drop cubes contained in another cube.
    std::vector<Cube> kept;
    for (std::size_t i = 0; i < v.size(); ++i) {
      // (quadratic in the cubes: a xor chain of 13 has 4096; a translation's time limit and
      // Ctrl-C must reach in here)
      if (i % 256 == 255) detail::poll_translation_budget("a guard");
      bool inside = false;
      for (std::size_t j = 0; j < v.size() && !inside; ++j)
        inside = i != j && v[i].subset_of(v[j]) && !(v[i] == v[j]);
      if (!inside) kept.push_back(v[i]);
    }
    v.swap(kept);
    // c&x | c&!x = c
    for (std::size_t i = 0; i < v.size() && !changed; ++i) {
      if (i % 256 == 255) detail::poll_translation_budget("a guard");
      for (std::size_t j = i + 1; j < v.size() && !changed; ++j) {
        const std::uint64_t x = single_clash(v[i], v[j]);
        if (x && (v[i].pos | v[i].neg | x) == (v[j].pos | v[j].neg | x) &&
            (v[i].pos & ~x) == (v[j].pos & ~x) && (v[i].neg & ~x) == (v[j].neg & ~x)) {
          v[i] = Cube{v[i].pos & ~x, v[i].neg & ~x};
          v.erase(v.begin() + static_cast<long>(j));
          changed = true;
        }
      }
    }
  }
}

Guard Guard::operator&(const Guard& o) const {
  if (is_true()) return o;
  if (o.is_true()) return *this;
  Guard r;
  r.cubes_.reserve(cubes_.size() * o.cubes_.size());
  for (const Cube& a : cubes_)
    for (const Cube& b : o.cubes_) {
      Cube c{a.pos | b.pos, a.neg | b.neg};
      if (c.consistent()) r.cubes_.push_back(c);
    }
  r.normalize();
  return r;
}

Guard Guard::operator|(const Guard& o) const {
  Guard r = *this;
  r.cubes_.insert(r.cubes_.end(), o.cubes_.begin(), o.cubes_.end());
  r.normalize();
  return r;
}

Guard Guard::operator!() const {
  Guard r = truth();
  for (const Cube& c : cubes_) {
    Guard not_c;  // !c = disjunction of the negated literals of c
    for (std::uint64_t m = c.pos; m; m &= m - 1) not_c.cubes_.push_back(Cube{0, m & (~m + 1)});
    for (std::uint64_t m = c.neg; m; m &= m - 1) not_c.cubes_.push_back(Cube{m & (~m + 1), 0});
    r = r & not_c;
    if (r.is_false()) break;
  }
  return r;
}

bool Guard::implies(const Guard& o) const {
  if (o.is_true() || is_false()) return true;
  return std::all_of(cubes_.begin(), cubes_.end(), [&](const Cube& c) { return cube_implies(c, o.cubes_); });
}

Guard Guard::canonical() const {
  Guard r = *this;
  r.normalize();
  auto& v = r.cubes_;
  bool added = true;
  while (added) {
    added = false;
    const std::size_t n = v.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        const std::uint64_t x = single_clash(v[i], v[j]);
        if (!x) continue;
        Cube c{(v[i].pos | v[j].pos) & ~x, (v[i].neg | v[j].neg) & ~x};
        if (std::none_of(v.begin(), v.end(), [&](const Cube& d) { return c.subset_of(d); })) {
          v.push_back(c);
          added = true;
        }
      }
    if (added) {  // drop non-prime cubes (contained in a new one); never merge here
      std::vector<Cube> kept;
      for (std::size_t i = 0; i < v.size(); ++i) {
        bool inside = false;
        for (std::size_t j = 0; j < v.size() && !inside; ++j) inside = i != j && v[i].subset_of(v[j]) && !(v[i] == v[j]);
        if (!inside) kept.push_back(v[i]);
      }
      std::sort(kept.begin(), kept.end());
      kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
      v.swap(kept);
    }
  }
  std::sort(v.begin(), v.end());
  return r;
}

std::uint64_t Guard::support() const {
  std::uint64_t s = 0;
  for (const Cube& c : cubes_) s |= c.pos | c.neg;
  return s;
}

std::string Guard::to_string(const std::vector<std::string>& aps) const {
  if (is_false()) return "false";
  if (is_true()) return "true";
  std::string out;
  for (std::size_t k = 0; k < cubes_.size(); ++k) {
    if (k) out += " | ";
    bool first = true;
    for (int i = 0; i < kMaxAps; ++i) {
      const std::uint64_t bit = std::uint64_t{1} << i;
      if (!((cubes_[k].pos | cubes_[k].neg) & bit)) continue;
      if (!first) out += " & ";
      first = false;
      if (cubes_[k].neg & bit) out += '!';
      out += i < static_cast<int>(aps.size()) ? ltl::quote_ap(aps[static_cast<std::size_t>(i)]) : "p" + std::to_string(i);
    }
  }
  return out;
}

std::string Guard::to_hoa() const {
  if (is_false()) return "f";
  if (is_true()) return "t";
  std::string out;
  for (std::size_t k = 0; k < cubes_.size(); ++k) {
    if (k) out += " | ";
    bool first = true;
    for (int i = 0; i < kMaxAps; ++i) {
      const std::uint64_t bit = std::uint64_t{1} << i;
      if (!((cubes_[k].pos | cubes_[k].neg) & bit)) continue;
      if (!first) out += '&';
      first = false;
      if (cubes_[k].neg & bit) out += '!';
      out += std::to_string(i);
    }
  }
  return out;
}

}  // namespace mvltl::automata
