// The sweep's per-point results as JSON: what `tubecert sweep --shard i/N` writes and
// `tubecert merge` reads back (docs/evaluation.md, "Partial results"). Doubles are written
// with the shortest text that reads back to the same double, so a merged result equals the
// unsplit one bit for bit.
#pragma once

#include <cstdint>
#include <string>

#include "tubecert/eval/sweep.h"

namespace tubecert::io {

/// FNV-1a (64 bit) of a file's bytes as 16 hex digits: ties partial results to one problem file.
std::string file_fingerprint(const std::string& bytes);

/// The sweep (one shard or the whole) with every point's outcome, columnar per controller.
/// `problem_fingerprint` is file_fingerprint of the problem file.
std::string sweep_points_json(const eval::SweepResult& sweep, const std::string& problem_fingerprint, int indent = -1);

/// Reads sweep_points_json back. Throws InputError naming `file` and the key on anything
/// malformed (wrong types, lengths, unknown controller names, counts out of range);
/// *problem_fingerprint receives the file's fingerprint.
eval::SweepResult sweep_from_json(const std::string& text, const std::string& file, std::string* problem_fingerprint);

}  // namespace tubecert::io
