// The exceptions of the invariance module.
//
// Three channels (docs/reliability.md "Exit statuses"):
//   - std::invalid_argument: API misuse (dimension mismatch, ε <= 0, a disturbance set W
//     without the origin in its interior, a gain K that does not make A_K Schur stable, ...);
//   - InvarianceError (a finding): the problem data leave no room for a set (an empty
//     tightened constraint set, no terminal set);
//   - IterationLimitError (a limit): an iterative construction did not terminate within the
//     cap of its Options. It is a LimitError, not an InvarianceError: reaching a cap says
//     nothing about the problem, so it must never be reported as a finding.
// what() says which set, the numbers involved and what to change.
#pragma once

#include <stdexcept>
#include <string>

#include "tubecert/error.h"
#include "tubecert/limits.h"

namespace tubecert {

/// A set of the tube construction cannot be delivered (e.g. X ⊖ Z is empty: the tube does
/// not fit inside the state constraints). The CLI reports it as a finding (exit status 1).
class InvarianceError : public Error {
 public:
  explicit InvarianceError(const std::string& what) : Error(ErrorKind::Finding, what) {}
};

/// An iterative construction (the mRPI index search of (M20), Gilbert–Tan's maximal
/// invariant set) reached its iteration cap without terminating. The message names the
/// Options field to raise and the state reached. The CLI reports it with exit status 3.
class IterationLimitError : public LimitError {
 public:
  using LimitError::LimitError;
};

}  // namespace tubecert
