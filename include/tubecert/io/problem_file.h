// Problem files: YAML text -> a validated, exact tubecert::Problem.
//
// The format is documented key by key in docs/problem-file.md; examples/reference.yaml is
// the reference example of docs/reference-example.md. Every number is read exactly from its scalar
// text with parse_decimal ("0.2" is 1/5, "5e-5" is 1/20000, "1/3" is 1/3); a scalar that
// is not a number is an error, never a silent 0. Unknown and duplicate keys are errors.
// Absent optional keys take the documented defaults (fill_defaults in problem.h and the
// member initialisers of Problem), then validate_problem() runs.
//
// Errors: tubecert::InputError, whose what() reads
//   <file>: <key path>: expected <expected>, got <got>
// with key paths in dots and [i] indices, e.g.
//   examples/x.yaml: plant.A[1][0]: expected a number, got "abc"
// YAML syntax errors use the key path "line L, column C".
#pragma once

#include <cstddef>
#include <string>

#include "tubecert/problem.h"

namespace tubecert::io {

/// Reads and validates a problem file. Throws tubecert::InputError (file, key path,
/// expected, got); an unreadable file is an InputError with an empty key path.
Problem load_problem(const std::string& path);

/// load_problem refuses larger files (InputError): a problem file is a page of YAML.
inline constexpr std::size_t kMaxProblemFileBytes = 4u << 20;

/// The bytes of an input file named by the user (`what` says which, e.g. "problem file"): it
/// must be a regular file of at most max_bytes bytes. A directory, a FIFO (which would block
/// the read) or a device (/dev/zero would be read forever) is refused before it is opened, a
/// larger file after max_bytes + 1 bytes. Throws InputError(path, "", …).
std::string read_input_file(const std::string& path, std::size_t max_bytes, const std::string& what);

/// Same from YAML text (file_name is used only in messages, in Problem::source_file and,
/// when the file has no `name`, for Problem::name as its stem).
Problem parse_problem(const std::string& yaml_text, const std::string& file_name);

}  // namespace tubecert::io
