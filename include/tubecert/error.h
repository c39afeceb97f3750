// The one base of the toolkit's errors, and what each kind of error means.
//
// Every error the library throws on purpose derives from tubecert::Error and carries a kind:
// the kind, not the class, says what the failure means, so a new error class cannot end up
// reported as something else by being derived from the wrong parent. The kinds:
//   * BadInput — the problem file, a run log, a partial result or an option is wrong
//     (InputError); the message names the file, the key, what was expected and what came;
//   * Finding  — the data are valid but a property the method needs does not hold, e.g. the
//     tube does not fit inside the constraints (InvarianceError);
//   * Limit    — a budget was reached (time, size, iteration caps: LimitError and its
//     subclasses); nothing was delivered and the message says what to change;
//   * Output   — a result could not be written where the user asked (io::OutputError);
//   * Internal — a computation failed that should not have (a certificate that could not be
//     formed, a solver that found no answer).
// exit_status() below is the one place where a kind becomes the tubecert program's exit status
// (docs/reliability.md "Exit statuses"); src/cli/exit_status.h maps every exception through it.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace tubecert {

enum class ErrorKind { BadInput, Finding, Limit, Output, Internal };

/// The kind's name in the JSON error object ({"error": {"kind": …}}, docs/json.md).
constexpr const char* error_kind_name(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::BadInput: return "bad_input";
    case ErrorKind::Finding: return "finding";
    case ErrorKind::Limit: return "limit";
    case ErrorKind::Output: return "output";
    case ErrorKind::Internal: return "internal";
  }
  return "internal";
}

/// The exit status of the tubecert program for an error of this kind: 1 a finding, 2 bad input
/// or an output that cannot be written (the location the user chose), 3 a limit or an internal
/// failure. A limit is never 1: it says nothing about the problem, only about the budget.
constexpr int exit_status(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::Finding: return 1;
    case ErrorKind::BadInput: return 2;
    case ErrorKind::Output: return 2;
    case ErrorKind::Limit: return 3;
    case ErrorKind::Internal: return 3;
  }
  return 3;
}

/// The base of the toolkit's errors. what() is the full one-line message; file() and key() name
/// the file and the key (or option) it concerns, "" when none.
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& what, std::string file = "", std::string key = "")
      : std::runtime_error(what), kind_(kind), file_(std::move(file)), key_(std::move(key)) {}
  ErrorKind kind() const noexcept { return kind_; }
  const std::string& file() const noexcept { return file_; }
  const std::string& key() const noexcept { return key_; }

 private:
  ErrorKind kind_;
  std::string file_, key_;
};

}  // namespace tubecert
