// tubecert bounds FILE: the theorem-bounds report (docs/method.md §2.5).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

#include "cli/command.h"
#include "cli/options.h"
#include "io/text_escape.h"
#include "tubecert/adaptive/bounds.h"
#include "tubecert/io/bounds_report.h"
#include "tubecert/io/problem_file.h"

namespace tubecert::cli {
namespace {

struct BoundsArgs {
  std::string file;
  double gamma0 = 0;
  double r_inf = -1;
  double l1_tolerance = BoundsOptions{}.l1_tolerance;
};

std::function<int(const GlobalOptions&)> setup_bounds(CLI::App& app) {
  auto args = std::make_shared<BoundsArgs>();
  CLI::App* sub = app.add_subcommand(
      "bounds",
      "Theorem bounds of the l1 adaptive layer (docs/method.md §2.5): certified l1 norms, lambda_theta, tau, "
      "gamma0*, (M15), gamma1, gamma2 and the modeling-error bound (M18) term by term");
  sub->add_option("file", args->file, "Problem file (YAML)")->required();
  sub->add_option("--gamma0", args->gamma0,
                  "Evaluate (M14)-(M18) at this gamma0 (must exceed gamma0*; default: gamma0*)")
      ->check(greater_than(0));
  sub->add_option("--r-inf", args->r_inf, "||r|| used in c2, (M15), (M18) (default: max |v| over V)")
      ->check(at_least(0));
  sub->add_option("--l1-tol", args->l1_tolerance, "Certified accuracy of every l1 norm (> 0, at most 0.01)")
      ->check(l1_tolerance())
      ->capture_default_str();
  return [args](const GlobalOptions& g) {
    Problem p = io::load_problem(args->file);
    BoundsOptions opt;
    opt.l1_tolerance = args->l1_tolerance;
    if (args->gamma0 > 0) opt.gamma0 = args->gamma0;
    if (args->r_inf >= 0) opt.r_inf = args->r_inf;
    TheoremBounds b = compute_bounds(p, opt);
    if (opt.gamma0 && b.gamma0_star.value && !(*opt.gamma0 > *b.gamma0_star.value))
      throw InputError("", "--gamma0", fmt::format("a value above gamma0* = {} (M14)", *b.gamma0_star.value),
                       fmt::format("{}", *opt.gamma0));
    // A norm certified less accurately than asked (rounding in double bounds the accuracy from
    // below): its value is still a proven upper bound, and the report shows its +- error.
    double worst = 0;
    for (const NormEntry* e : {&b.G, &b.C, &b.kgHC, &b.H_kg_C_minus_1, &b.H_one_minus_C_kg, &b.H_H1, &b.H1})
      worst = std::max(worst, e->error);
    worst = std::max(worst, b.x_in_error);  // the free-response peak (M12), by the same rule
    if (worst > opt.l1_tolerance)
      std::cerr << fmt::format("tubecert: note: an l1 norm or the free-response peak (M12) is certified to +-{:.3g} "
                               "only, not to the requested --l1-tol {:g} (rounding in double limits the accuracy; "
                               "the bounds stay proven)\n",
                               worst, opt.l1_tolerance);
    const std::string json = io::bounds_report_json(p, b) + "\n";
    write_result(g, "bounds.json", json);
    std::cout << (g.json ? json : io::bounds_report_text(p, b));
    // A premise of the theory that fails is a finding (exit 1), reported with everything that
    // can still be computed; input is bad (exit 2) only when it cannot be evaluated.
    int status = kOk;
    if (!b.lambda_condition_holds) {
      std::cerr << "tubecert: finding: " << io::text_escape(args->file)
                << ": uncertainty.theta / l1.filter: lambda_theta = ||G|| L_theta < 1 (M10) fails, lambda_theta = "
                << b.lambda_theta << "; the l1 design condition fails (widen the filter bandwidth or "
                << "shrink Theta)\n";
      status = kCertificateFailed;
    }
    if (!b.assumption2_holds) {
      std::cerr << "tubecert: finding: " << io::text_escape(args->file)
                << ": Assumption A2 (M13) fails: gamma0* and the bounds (M14)-(M18) are undefined (see the report; "
                << "a smaller Lyapunov matrix R or a smaller Theta can restore it)\n";
      status = kCertificateFailed;
    }
    if (b.gamma0_star.value && !std::isfinite(*b.gamma0_star.value)) {
      // An infinite bound proves nothing: it is reported as such, not as a bound that holds.
      std::cerr << "tubecert: finding: " << io::text_escape(args->file) << ": gamma0* (M14) and the bounds after it "
                << "exceed the range of double (||r|| = " << b.r_inf << "): infinite bounds prove nothing (a smaller "
                << "--r-inf, V or Theta gives finite ones)\n";
      status = kCertificateFailed;
    }
    return status;
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("bounds", setup_bounds);
}  // namespace tubecert::cli
