// The exceptions of the invariance module.
//
// Two channels (docs/reliability.md "Exit statuses"):
//   - std::invalid_argument: API misuse (dimension mismatch, ε <= 0, a disturbance set W
//     without the origin in its interior, a gain K that does not make A_K Schur stable, ...);
//   - InvarianceError and its subclass below: an algorithm of this module could not deliver
//     the set it promises within the limits of its Options, or the problem data leave no
//     room for the set (an empty tightened constraint set). what() says which set, the
//     numbers involved and what to change.
#pragma once

#include <stdexcept>
#include <string>

namespace tubecert {

/// A set of the tube construction cannot be delivered (e.g. X ⊖ Z is empty: the tube does
/// not fit inside the state constraints). The CLI reports it as a finding (exit status 1).
class InvarianceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An iterative construction (the mRPI index search of (M20), Gilbert–Tan's maximal
/// invariant set) reached its iteration cap without terminating. The message names the
/// Options field to raise and the state reached.
class IterationLimitError : public InvarianceError {
 public:
  using InvarianceError::InvarianceError;
};

}  // namespace tubecert
