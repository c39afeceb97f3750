// The sweep's per-point results as JSON: what `tubecert sweep --shard i/N` writes and
// `tubecert merge` reads back (docs/evaluation.md, "Partial results"). Doubles are written
// with the shortest text that reads back to the same double, so a merged result equals the
// unsplit one bit for bit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tubecert/eval/sweep.h"
#include "tubecert/problem.h"

namespace tubecert::io {

/// FNV-1a (64 bit) of a file's bytes as 16 hex digits: ties partial results to one problem file.
std::string file_fingerprint(const std::string& bytes);

/// The sweep (one shard or the whole) with every point's outcome, columnar per controller.
/// `problem_fingerprint` is file_fingerprint of the problem file.
std::string sweep_points_json(const eval::SweepResult& sweep, const std::string& problem_fingerprint, int indent = -1);
/// The same opened by the envelope of docs/json.md (command "sweep", the problem's name and
/// file, the version): what `sweep --shard i/N` and `--points` write.
std::string sweep_points_json(const eval::SweepResult& sweep, const std::string& problem_fingerprint,
                              const Problem& problem, int indent = -1);

/// Reads sweep_points_json back. Throws InputError naming `file` and the key on anything
/// malformed (wrong types, lengths, unknown controller names, counts out of range);
/// *problem_fingerprint receives the file's fingerprint.
eval::SweepResult sweep_from_json(const std::string& text, const std::string& file, std::string* problem_fingerprint);

/// Checks that every record of `sweep` (one point of one controller) is one that a run of N
/// steps can produce (N: the problem's simulation length), so that a part that contradicts
/// itself is refused rather than reported from: steps <= N; feasible exactly when there is no
/// failure (and likewise feasible_outer); the failure's step -1 without one, steps for an
/// unsolved QP, steps - 1 for x(k+1) outside X, below steps for an input violation; a run of
/// fewer than N steps has a failure of both notions; qp_count = steps (+1 for an unsolved QP)
/// for MPC and RMPC, 0 otherwise; certificate columns only for the tube controllers; costs and
/// the final error 0 unless the run completed. Grid point i lies in part_files[i mod count]
/// (count = part_files.size(), shard 1 first), as entry i / count; the InputError names that
/// file, the controller's column and that entry ("controllers[6].feasible[0]").
void check_sweep_records(const eval::SweepResult& sweep, int N, const std::vector<std::string>& part_files);

}  // namespace tubecert::io
