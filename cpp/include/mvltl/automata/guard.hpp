#pragma once
/// \file guard.hpp
/// Edge labels: Boolean functions over the automaton's atomic propositions, kept as a
/// disjunction of cubes over an AP bitset (bit i = AP i; at most 64 APs).
///
/// The violation distance of the paper (Sec. IV-A, Def. 5) is exact and cheap on this form:
/// D_V(σ, guard) = min over cubes of popcount(pos & ~σ) + popcount(neg & σ), which is the
/// Hamming distance from σ to the nearest letter satisfying the guard (every satisfying
/// letter lies in some cube, and every cube contains a letter at that distance).
/// Nothing here enumerates the 2^AP letters.
#include <cstdint>
#include <string>
#include <vector>

namespace mvltl::automata {

using Letter = std::uint64_t;  ///< the set of true APs, as a bitset
constexpr int kMaxAps = 64;

struct Cube {
  std::uint64_t pos = 0;  ///< APs that must be true
  std::uint64_t neg = 0;  ///< APs that must be false
  bool operator==(const Cube& o) const { return pos == o.pos && neg == o.neg; }
  bool operator<(const Cube& o) const { return pos != o.pos ? pos < o.pos : neg < o.neg; }
  bool consistent() const { return (pos & neg) == 0; }
  bool contains(Letter s) const { return (pos & ~s) == 0 && (neg & s) == 0; }
  /// this ⊆ o as sets of letters (o has fewer constraints).
  bool subset_of(const Cube& o) const { return (o.pos & ~pos) == 0 && (o.neg & ~neg) == 0; }
  int distance(Letter s) const { return __builtin_popcountll(pos & ~s) + __builtin_popcountll(neg & s); }
};

/// A DNF guard. Invariant after `normalize`: no inconsistent cube, no cube contained in
/// another, sorted. The empty guard is false; a guard holding the empty cube is true.
class Guard {
 public:
  Guard() = default;
  static Guard truth() { Guard g; g.cubes_.push_back(Cube{}); return g; }
  static Guard falsity() { return Guard(); }
  static Guard literal(int ap, bool positive);
  static Guard from_cube(Cube c);

  const std::vector<Cube>& cubes() const { return cubes_; }
  bool is_false() const { return cubes_.empty(); }
  bool is_true() const { return cubes_.size() == 1 && cubes_[0].pos == 0 && cubes_[0].neg == 0; }
  bool contains(Letter s) const;
  /// D_V of the paper; a large number (kMaxAps + 1) for the false guard.
  int distance(Letter s) const;

  Guard operator&(const Guard& o) const;
  Guard operator|(const Guard& o) const;
  Guard operator!() const;
  bool operator==(const Guard& o) const { return cubes_ == o.cubes_; }
  bool operator!=(const Guard& o) const { return !(*this == o); }

  /// Semantic implication (every letter of *this satisfies o). Exact; worst case
  /// exponential in the APs the guards mention, linear on the guards met in practice.
  bool implies(const Guard& o) const;
  bool equivalent(const Guard& o) const { return implies(o) && o.implies(*this); }
  /// Some letter satisfies both (two cubes without a contradicting literal; no allocation).
  bool intersects(const Guard& o) const {
    for (const Cube& a : cubes_)
      for (const Cube& b : o.cubes_)
        if ((a.pos & b.neg) == 0 && (a.neg & b.pos) == 0) return true;
    return false;
  }

  /// The Blake canonical form (all prime implicants): equal functions give equal guards.
  Guard canonical() const;

  /// Spot syntax with the given AP names, e.g. `a & !b | c`; `true`/`false`.
  std::string to_string(const std::vector<std::string>& aps) const;
  /// HOA label syntax over AP indices, e.g. `0&!1 | 2`; `t`/`f`.
  std::string to_hoa() const;
  std::uint64_t support() const;  ///< APs mentioned

  void normalize();  ///< re-establishes the invariant; merges c&x | c&!x into c

 private:
  std::vector<Cube> cubes_;
};

}  // namespace mvltl::automata
