// The keys that open every command's JSON object (docs/json.md, "The envelope"): which
// command wrote it, for which problem (its name and the path as given), with which tubecert.
// The writers in src/io and proofs_check call put_envelope; docs/schema/common.schema.json
// states the same keys for the tests and for readers of the output.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "tubecert/problem.h"

namespace tubecert::io {

/// The version of the tubecert that wrote a result (the project version of CMakeLists.txt).
const char* tubecert_version();

/// Sets j["command"], j["problem"] (the problem's name), j["problem_file"] (problem.source_file,
/// the path as it was given; "" for a problem built in code) and j["tubecert_version"].
void put_envelope(nlohmann::json& j, const std::string& command, const Problem& problem);

/// The same with the name and the path given separately.
void put_envelope(nlohmann::json& j, const std::string& command, const std::string& problem_name,
                  const std::string& problem_file);

}  // namespace tubecert::io
