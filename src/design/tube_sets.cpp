// The sets of both tube models (include/tubecert/design/tube_sets.h).
#include "tubecert/design/tube_sets.h"

#include <chrono>
#include <stdexcept>

#include "tubecert/invariance/max_invariant.h"
#include "tubecert/invariance/tightening.h"
#include "tubecert/limits.h"

namespace tubecert::design {

std::vector<TubeSetsOutcome> compute_tube_sets_each(const Design& design, const SetBundleOptions& options) {
  if (!design.has_tube_models)
    throw std::invalid_argument("compute_tube_sets: the design was made without its tube models");
  std::vector<TubeSetsOutcome> out;
  for (const TubeModel* m : {&design.rmpc, &design.rmpc_l1}) {
    TubeSetsOutcome o;
    o.model = *m;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const LimitStage stage("model " + m->key);  // limit messages name the model
      TubeSets t;
      t.model = *m;
      t.sets = compute_set_bundle(m->set_model(), options);
      t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      o.sets = std::move(t);
    } catch (const IterationLimitError& e) {
      throw IterationLimitError(m->key + ": " + e.what());
    } catch (const InvarianceError& e) {
      o.failure = m->key + ": " + e.what();
    }
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<TubeSets> compute_tube_sets_all(const Design& design, const SetBundleOptions& options) {
  std::vector<TubeSets> out;
  for (TubeSetsOutcome& o : compute_tube_sets_each(design, options)) {
    if (o.sets) {
      out.push_back(std::move(*o.sets));
      continue;
    }
    TubeSets t;
    t.model = o.model;
    t.failure = o.failure;
    const Eigen::Index n = o.model.X.dim();
    t.sets.explicit_sets = options.explicit_sets == ExplicitSets::Always ||
                           (options.explicit_sets == ExplicitSets::Auto && n <= 2);  // as compute_set_bundle
    t.sets.A_K = o.model.A + o.model.B * o.model.K;
    t.sets.K_H = Polytope::empty(n);
    // The nominal MPC's terminal set needs no tube: {x ∈ X : K x ∈ V}, maximal invariant.
    const LimitStage stage("model " + o.model.key + ", the nominal terminal set");
    const MaxInvariantResult xn = max_invariant_set(t.sets.A_K, admissible_set(o.model.X, o.model.K, o.model.V),
                                                    options.max_invariant);
    t.sets.Xf_nominal = xn.set;
    t.sets.Xf_nominal_iterations = xn.iterations;
    t.nominal_terminal_set = !xn.set.is_empty();
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<TubeSets> compute_tube_sets(const Design& design, const SetBundleOptions& options) {
  std::vector<TubeSets> out;
  for (TubeSetsOutcome& o : compute_tube_sets_each(design, options)) {
    if (!o.sets) throw InvarianceError(o.failure);
    out.push_back(std::move(*o.sets));
  }
  return out;
}

}  // namespace tubecert::design
