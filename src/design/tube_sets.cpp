// The sets of both tube models (include/tubecert/design/tube_sets.h).
#include "tubecert/design/tube_sets.h"

#include <chrono>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include "tubecert/invariance/max_invariant.h"
#include "tubecert/invariance/tightening.h"
#include "tubecert/limits.h"

namespace tubecert::design {

const char* model_key(ModelId id) { return id == ModelId::Rmpc ? "rmpc" : "rmpc_l1"; }

namespace {

// One model's sets, or its finding (the tube does not fit) in o.failure.
void compute_model(const TubeModel& m, const SetBundleOptions& options, TubeSetsOutcome& o) {
  o.model = m;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const LimitStage stage("model " + m.key);  // limit messages name the model
    TubeSets t;
    t.model = m;
    t.sets = compute_set_bundle(m.set_model(), options);
    t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    o.sets = std::move(t);
  } catch (const IterationLimitError& e) {
    throw IterationLimitError(m.key + ": " + e.what());
  } catch (const InvarianceError& e) {
    o.failure = m.key + ": " + e.what();
  }
}

}  // namespace

PerModel<TubeSetsOutcome> compute_tube_sets_each(const Design& design, const SetBundleOptions& options) {
  if (!design.has_tube_models)
    throw std::invalid_argument("compute_tube_sets: the design was made without its tube models");
  PerModel<TubeSetsOutcome> out;
  PerModel<std::exception_ptr> error;
  // `outer`: the caller's open stages, replayed on the second thread (LimitStage is per thread).
  auto run = [&](ModelId id, const std::string* outer = nullptr) {
    try {
      std::optional<LimitStage> stage;
      if (outer && !outer->empty()) stage.emplace(*outer);
      compute_model(id == ModelId::Rmpc ? design.rmpc : design.rmpc_l1, options, out[id]);
    } catch (...) {
      error[id] = std::current_exception();
    }
  };
  const bool parallel = options.threads >= 2 || (options.threads == 0 && std::thread::hardware_concurrency() >= 2);
  bool ran = false;
  if (parallel) {
    // rmpc_l1 on a second thread; an error of rmpc is raised when both have ended.
    const std::string outer = LimitStage::current();
    try {
      std::thread worker([&] { run(ModelId::RmpcL1, &outer); });
      run(ModelId::Rmpc);
      worker.join();
      ran = true;
    } catch (const std::system_error&) {  // no thread to be had: one after the other below
      ran = false;
    }
  }
  if (!ran)
    for (const ModelId id : kModelIds) {
      run(id);
      if (error[id]) break;  // as before: the first model's error stops the computation
    }
  for (const ModelId id : kModelIds)
    if (error[id]) std::rethrow_exception(error[id]);
  return out;
}

ModelSets compute_tube_sets_all(const Design& design, const SetBundleOptions& options) {
  ModelSets out;
  PerModel<TubeSetsOutcome> each = compute_tube_sets_each(design, options);
  for (const ModelId id : kModelIds) {
    TubeSetsOutcome& o = each[id];
    if (o.sets) {
      out[id] = std::move(*o.sets);
      continue;
    }
    TubeSets& t = out[id];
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
  }
  return out;
}

ModelSets compute_tube_sets(const Design& design, const SetBundleOptions& options) {
  ModelSets out;
  PerModel<TubeSetsOutcome> each = compute_tube_sets_each(design, options);
  for (const ModelId id : kModelIds) {
    if (!each[id].sets) throw InvarianceError(each[id].failure);
    out[id] = std::move(*each[id].sets);
  }
  return out;
}

}  // namespace tubecert::design
