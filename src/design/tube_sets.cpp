#include "tubecert/design/tube_sets.h"

#include <chrono>
#include <stdexcept>

namespace tubecert::design {

std::vector<TubeSets> compute_tube_sets(const Design& design, const SetBundleOptions& options) {
  if (!design.has_tube_models)
    throw std::invalid_argument("compute_tube_sets: the design was made without its tube models");
  std::vector<TubeSets> out;
  for (const TubeModel* m : {&design.rmpc, &design.rmpc_l1}) {
    TubeSets t;
    t.model = *m;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      t.sets = compute_set_bundle(m->set_model(), options);
    } catch (const IterationLimitError& e) {
      throw IterationLimitError(m->key + ": " + e.what());
    } catch (const InvarianceError& e) {
      throw InvarianceError(m->key + ": " + e.what());
    }
    t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace tubecert::design
