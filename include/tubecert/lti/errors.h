// The exceptions of the lti module.
//
// Two kinds (docs/reliability.md "Exit statuses"):
//   - std::invalid_argument: API misuse (mismatched sizes, NaN entries, bad options);
//   - the classes below: a mathematical property the caller needs does not hold, or a result
//     cannot be certified. They say which property and give the numbers in what().
// CertificationError and RiccatiError are tubecert::Error of kind Internal (TapLimitError, a
// CertificationError, is of kind Limit). UnstableError, ImproperError and IllPosedLoopError stay
// std::domain_error, as their callers catch them: a property of the caller's system, which the
// problem check establishes before any of these functions runs, so one reaching the program is
// an internal failure (exit status 3), the status of every exception outside tubecert::Error.
#pragma once

#include <stdexcept>
#include <string>

#include "tubecert/error.h"

namespace tubecert::lti {

/// A system or matrix that must be Schur stable (spectral radius < 1) is not.
class UnstableError : public std::domain_error {
 public:
  using std::domain_error::domain_error;
};

/// A transfer function that must be proper (deg num <= deg den) is not. The message says
/// "not proper: relative degree -d".
class ImproperError : public std::domain_error {
 public:
  using std::domain_error::domain_error;
};

/// A feedback interconnection whose algebraic loop (I - sign D_g D_k) is singular or too
/// ill-conditioned to be formed.
class IllPosedLoopError : public std::domain_error {
 public:
  using std::domain_error::domain_error;
};

/// A quantity that must come with a certificate (an ℓ1 norm with a proven error bound, a
/// contraction certificate) could not be certified within the limits of its Options.
class CertificationError : public Error {
 public:
  explicit CertificationError(const std::string& what, ErrorKind kind = ErrorKind::Internal) : Error(kind, what) {}
};

/// The discrete algebraic Riccati equation has no stabilising solution that the solver could
/// find to its residual tolerance ((A, B) not stabilisable, or a numerically hopeless case).
class RiccatiError : public Error {
 public:
  explicit RiccatiError(const std::string& what) : Error(ErrorKind::Internal, what) {}
};

}  // namespace tubecert::lti
