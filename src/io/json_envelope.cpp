// The envelope of the JSON results (src/io/json_envelope.h).
#include "io/json_envelope.h"

// CMakeLists.txt defines it for this file from project(... VERSION ...).
#ifndef TUBECERT_VERSION
#error "TUBECERT_VERSION must be defined (CMakeLists.txt sets it for src/io/json_envelope.cpp)"
#endif

namespace tubecert::io {

const char* tubecert_version() { return TUBECERT_VERSION; }

void put_envelope(nlohmann::json& j, const std::string& command, const std::string& problem_name,
                  const std::string& problem_file) {
  j["command"] = command;
  j["problem"] = problem_name;
  j["problem_file"] = problem_file;
  j["tubecert_version"] = tubecert_version();
}

void put_envelope(nlohmann::json& j, const std::string& command, const Problem& problem) {
  put_envelope(j, command, problem.name, problem.source_file);
}

}  // namespace tubecert::io
