// The SetBundle stage (docs/architecture.md "Data flow") for a Design: the exact sets of both tube models
// (invariance/set_bundle.h) with their certificates and timings.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "tubecert/design/design.h"
#include "tubecert/invariance/set_bundle.h"

namespace tubecert::design {

/// The two tube models, by name: rmpc is the tube MPC of (A_m, b, W), rmpc_l1 that of
/// (A_m, b_ℓ1, W_ℓ1) on the ℓ1 loop (design.h).
enum class ModelId { Rmpc, RmpcL1 };
inline constexpr std::array<ModelId, 2> kModelIds{ModelId::Rmpc, ModelId::RmpcL1};
/// "rmpc" or "rmpc_l1": the key of the problem file and of every report.
const char* model_key(ModelId id);

/// One T for each tube model, by name (`rmpc`, `rmpc_l1`, or `[ModelId]`); a range over both
/// in the order rmpc, rmpc_l1.
template <class T>
struct PerModel {
  T rmpc{};
  T rmpc_l1{};

  T& operator[](ModelId id) { return id == ModelId::Rmpc ? rmpc : rmpc_l1; }
  const T& operator[](ModelId id) const { return id == ModelId::Rmpc ? rmpc : rmpc_l1; }

  template <class Owner, class Value>
  class Iterator {
   public:
    Iterator(Owner* owner, std::size_t i) : owner_(owner), i_(i) {}
    Value& operator*() const { return (*owner_)[kModelIds[i_]]; }
    Value* operator->() const { return &**this; }
    Iterator& operator++() {
      ++i_;
      return *this;
    }
    bool operator==(const Iterator& o) const { return i_ == o.i_; }

   private:
    Owner* owner_;
    std::size_t i_;
  };
  Iterator<PerModel, T> begin() { return {this, 0}; }
  Iterator<PerModel, T> end() { return {this, kModelIds.size()}; }
  Iterator<const PerModel, const T> begin() const { return {this, 0}; }
  Iterator<const PerModel, const T> end() const { return {this, kModelIds.size()}; }
};

/// A tube model with its sets. From compute_tube_sets_all it may also be a stand-in for a model
/// whose tube does not fit (`failure` says why): then `sets` holds no tube sets (K̄ and the
/// certificates empty, K_H the empty set) and only the nominal terminal set Xf_nominal, which
/// needs no tube, so that the nominal MPC of the same model still runs (when Xf_nominal is
/// empty too, `nominal_terminal_set` is false and that MPC does not run either).
struct TubeSets {
  TubeModel model;
  SetBundle sets;
  double seconds = 0;  ///< wall time to compute and certify `sets`
  std::string failure;  ///< "" when the tube fits; otherwise the InvarianceError's message
  bool nominal_terminal_set = true;  ///< Xf_nominal exists (always true when the tube fits)
  bool fits() const { return failure.empty(); }
};

/// One model's outcome: its sets, or why it has none (the tube does not fit, no terminal set:
/// an InvarianceError's message with the numbers behind it).
struct TubeSetsOutcome {
  TubeModel model;
  std::optional<TubeSets> sets;
  std::string failure;  ///< "" when sets is present
};

/// The sets of both tube models (design.rmpc and design.rmpc_l1).
using ModelSets = PerModel<TubeSets>;

/// Both models, each on its own: a model whose tube does not fit does not stop the other.
/// Throws IterationLimitError (with the model key in front) and what compute_set_bundle
/// throws for misuse (rmpc's first when both throw). With options.threads != 1 the models are
/// computed on two threads at once (the limit messages keep the caller's stages; an error is
/// raised when both have ended, and the memory of both is held at once).
PerModel<TubeSetsOutcome> compute_tube_sets_each(const Design& design, const SetBundleOptions& options = {});

/// Both models: a model whose tube does not fit is a stand-in (see TubeSets) instead of
/// stopping the other. Throws what compute_tube_sets_each throws.
ModelSets compute_tube_sets_all(const Design& design, const SetBundleOptions& options = {});

/// The sets of design.rmpc and design.rmpc_l1 (the design must have its tube models). Throws
/// what compute_set_bundle throws; an InvarianceError (the tube does not fit, no terminal set)
/// is rethrown as InvarianceError with the model key in front, and an IterationLimitError
/// likewise as IterationLimitError.
ModelSets compute_tube_sets(const Design& design, const SetBundleOptions& options = {});

}  // namespace tubecert::design
