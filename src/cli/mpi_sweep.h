// The sweep under MPI (when tubecert is built with it and started by mpirun with R > 1
// ranks): rank r sweeps shard r+1 of R, the ranks send their partial results to rank 0,
// which merges them into exactly the unsplit result (the same code as `tubecert merge`).
#pragma once

#include <optional>

#include "tubecert/control/controllers.h"
#include "tubecert/eval/sweep.h"

namespace tubecert::cli {

/// True when this tubecert was built with MPI.
bool mpi_built();

/// The sweep: plain eval::run_sweep when not under mpirun (or built without MPI); under
/// mpirun the merged result on rank 0 and nullopt on the other ranks. Throws InputError
/// when --shard is combined with several ranks.
std::optional<eval::SweepResult> mpi_sweep(const control::ControllerSuite& suite, const eval::Grid& grid,
                                           eval::SweepOptions options);

}  // namespace tubecert::cli
