// How the program ends on an exception: the one place where what was thrown becomes the exit
// status, the kind of the JSON error object and the prefix of the message on stderr
// (docs/reliability.md "Exit statuses"). main.cpp and mpi_sweep.cpp call it; the status of a
// tubecert::Error comes from exit_status(kind) in tubecert/error.h, never from its class, so
// the order of catch clauses cannot turn one kind into another. Header-only so that
// tests/test_error_kinds.cpp checks the same code the program runs.
#pragma once

#include <exception>
#include <filesystem>
#include <new>
#include <string>

#include "tubecert/error.h"
#include "tubecert/io/user_number.h"

namespace tubecert::cli {

/// What the program reports for an exception.
struct ErrorOutcome {
  int status = 3;            ///< the exit status
  std::string kind;          ///< the JSON error object's kind: bad_input, finding, limit, output, internal
  std::string prefix;        ///< before the message on stderr: "error: ", "limit: ", "internal error: " …
  std::string message, file, key;
};

/// The prefix of the stderr message for a kind.
inline const char* error_prefix(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::BadInput:
    case ErrorKind::Output: return "error: ";
    case ErrorKind::Finding: return "finding: ";
    case ErrorKind::Limit: return "limit: ";
    case ErrorKind::Internal: return "internal error: ";
  }
  return "internal error: ";
}

/// The outcome of an exception `e` (a std::exception or anything derived from it; anything else
/// is rethrown). Besides tubecert::Error: std::bad_alloc is the memory limit (its message is
/// `out_of_memory_message`), a std::filesystem::filesystem_error is a path the user gave that
/// the system refuses (bad input), any other std::exception an internal failure.
inline ErrorOutcome classify_exception(std::exception_ptr e, const char* out_of_memory_message) {
  const auto of_kind = [](ErrorKind k, std::string message, std::string file = "", std::string key = "") {
    return ErrorOutcome{exit_status(k), error_kind_name(k), error_prefix(k), std::move(message), std::move(file),
                        std::move(key)};
  };
  try {
    std::rethrow_exception(e);
  } catch (const Error& x) {
    return of_kind(x.kind(), x.what(), x.file(), x.key());
  } catch (const std::bad_alloc&) {
    return of_kind(ErrorKind::Limit, out_of_memory_message);
  } catch (const std::filesystem::filesystem_error& x) {
    const std::string path = io::printable(x.path1().string(), 60);
    return of_kind(ErrorKind::BadInput, path + ": " + x.code().message(), path);
  } catch (const std::exception& x) {
    return of_kind(ErrorKind::Internal, x.what());
  }
}

}  // namespace tubecert::cli
