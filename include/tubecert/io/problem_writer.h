// Problem files written back: a Problem as YAML text in the format of docs/problem-file.md,
// which io::load_problem reads back to the same exact data.
//
// Every number is written exactly: a rational whose expansion terminates as its decimal
// ("0.055", "1e-07" is never used: "0.0000001"), any other as "p/q". Every key is written out,
// defaults included (c, k_m, rho_hat0, lyapunov_R, cbar, Q, R, N, H, mrpi_epsilon, V, r_max, the
// evaluation keys); W, W_l1, E_u and trajectory_x0 only when the problem has them. Sets given as
// boxes stay boxes. What a Problem does not keep is not written: plant.sample_time, the
// comments and the `tune:` section of the file the problem came from.
#pragma once

#include <string>
#include <vector>

#include "tubecert/problem.h"

namespace tubecert::io {

/// The exact text of `q` as a problem file reads it: its decimal expansion when it terminates
/// and has at most `max_chars` characters, otherwise "p/q".
std::string exact_number_text(const Rational& q, std::size_t max_chars = 40);

/// The problem as a problem file. `header` lines are written first, each as a YAML comment
/// ("# " is prepended; a line break inside a line starts a new comment line).
std::string problem_yaml(const Problem& p, const std::vector<std::string>& header = {});

}  // namespace tubecert::io
