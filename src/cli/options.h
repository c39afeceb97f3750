// One policy for the values of every command-line option (CLI11 validators), so that the
// command line and the problem file accept the same numbers (io/user_number.h):
//   - a value is never empty ("--out ''" is an error, not "no --out");
//   - a FLOAT option takes a number by the problem file's rule (no nan, inf, hex, 1e400,
//     1e-400, digit separators, nor more than 64 characters; a fraction p/q is read exactly
//     and passed on as the nearest double);
//   - an INT or UINT option takes an integer that its type holds;
//   - bounds are said in plain words ("expected a number > 0, got '-1'").
// Values in messages are shown escaped and cut (io::printable).
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include <string>
#include <vector>

#include "tubecert/geometry/rational.h"
#include "tubecert/problem.h"

namespace tubecert {
struct Problem;
}

namespace tubecert::cli {

/// The policy above on every option of `app` and of its subcommands (flags excepted).
void apply_option_policy(CLI::App& app);

/// Bounds (each also checks the number rule, so its message comes first whatever the order).
/// The bounds are exact (between(0, Rational(1, 100)) is [0, 1/100], not the double 0.01).
CLI::Validator greater_than(const Rational& lo);
CLI::Validator at_least(const Rational& lo);
CLI::Validator between(const Rational& lo, const Rational& hi);
/// The most steps a run of simulate-l1, disturbance or proofs-check may take: every step is
/// kept (about 1 KB of JSON each for simulate-l1), so an absurd count is refused up front
/// instead of exhausting memory. The same bound as the problem file's mpc.N.
inline constexpr int kMaxRunSteps = static_cast<int>(kMaxSimulationSteps);
/// A step-count option: an integer from 1 to kMaxRunSteps.
CLI::Validator run_steps();

/// --l1-tol: > 0 and at most 0.01 (a looser "certified" norm is not one: at 1e-2 the norms
/// behind lambda_theta < 1 are already blurred in their second digit).
CLI::Validator l1_tolerance();

/// One of the given words ("expected one of auto, ipopt, pattern, got 'x'").
CLI::Validator one_of(std::vector<std::string> words);

/// A comma-separated list of numbers given to `option`: each by the number rule, none empty
/// ("1,,2" and "1," are errors). Throws InputError naming the option.
std::vector<double> parse_number_list(const std::string& text, const std::string& option);

/// The same list, exact (as the problem file reads numbers).
std::vector<Rational> parse_exact_list(const std::string& text, const std::string& option);

/// The list as a vector of exactly n numbers ("expected 2 comma-separated numbers, got 3"),
/// exact or as doubles.
QVector exact_vector(const std::string& text, const std::string& option, Eigen::Index n);
Eigen::VectorXd number_vector(const std::string& text, const std::string& option, Eigen::Index n);

/// The initial state of simulate and simulate-l1: --x0 (`text`, n numbers, exactly inside X,
/// as evaluation.trajectory_x0 must be) or, when empty, the problem's trajectory_x0. Throws
/// InputError naming --x0.
Eigen::VectorXd initial_state(const std::string& text, const Problem& p);

}  // namespace tubecert::cli
