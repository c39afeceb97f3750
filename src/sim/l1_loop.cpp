#include "tubecert/sim/l1_loop.h"

#include <stdexcept>

namespace tubecert::sim {

L1Run simulate_l1_loop(const adaptive::L1Design& design, const Plant& plant, const Eigen::VectorXd& x0,
                       const std::vector<double>& r) {
  const Eigen::Index n = design.n();
  if (plant.n() != n || x0.size() != n)
    throw std::invalid_argument("simulate_l1_loop: plant, design and x0 must agree in n");
  adaptive::L1Controller ctrl(design);
  const std::size_t N = r.size();
  L1Run run;
  run.x.reserve(N + 1);
  run.x.push_back(x0);
  for (auto* v : {&run.x_hat, &run.x_id, &run.rho_hat, &run.w}) v->reserve(N);
  for (auto* v : {&run.r, &run.u, &run.u_a, &run.eta_hat}) v->reserve(N);
  for (std::size_t k = 0; k < N; ++k) {
    const Eigen::VectorXd& x = run.x.back();
    const double u = ctrl.step(x, r[k]);
    Eigen::VectorXd x_next = plant.next(x, u);
    const Eigen::VectorXd ideal = design.A_m * x + design.b_l1 * r[k];
    Eigen::VectorXd w = x_next - ideal;
    run.r.push_back(r[k]);
    run.u.push_back(u);
    run.u_a.push_back(ctrl.u_a());
    run.eta_hat.push_back(ctrl.eta_hat());
    run.rho_hat.push_back(ctrl.rho_hat());
    run.x_hat.push_back(ctrl.x_hat());
    run.x_id.push_back(ctrl.x_id());
    const bool ok = x_next.allFinite() && w.allFinite();
    run.w.push_back(std::move(w));
    run.x.push_back(std::move(x_next));
    if (!ok) {
      run.finite = false;
      break;
    }
  }
  return run;
}

}  // namespace tubecert::sim
