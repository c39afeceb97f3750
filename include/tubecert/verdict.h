// The one shape of a verdict in tubecert: what is claimed, and whether it was shown to hold.
//
// Each verdict type of the library is a Verdict with its evidence beside it:
//   Certificate       (invariance/certificates.h)  a claim about sets, with its exact margin;
//   sim::RunCertificate (sim/closed_loop.h)        a claim checked at every step of one run, with
//                                                  the worst margin over the steps and its step;
//   eval::CheckLine   (eval/checks.h)              one line of the certify verdict, a check or a
//                                                  finding, with its numbers in words.
// The margins differ because the evidence does: a set certificate's margin is an exact rational,
// a run's is the exact value rounded or a filter's estimate, a check line's is text.
//
// Nothing holds by default: `holds` is false until whoever evaluates the claim sets it. A claim
// that holds for want of a case to check says so in its evidence (a run certificate that no step
// evaluated has evaluations == 0, a set certificate with an empty inner set says "vacuous").
#pragma once

#include <string>
#include <type_traits>
#include <vector>

namespace tubecert {

struct Verdict {
  std::string name;  ///< what is claimed, e.g. "A_K Z ⊕ W ⊆ Z" or "x(k) ∈ X"
  bool holds = false;
};

/// True iff every verdict holds (true for an empty list).
template <class V>
bool all_hold(const std::vector<V>& verdicts) {
  static_assert(std::is_base_of_v<Verdict, V>, "all_hold: a list of verdicts");
  for (const V& v : verdicts)
    if (!v.holds) return false;
  return true;
}

}  // namespace tubecert
