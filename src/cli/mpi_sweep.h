// The sweep under MPI (when tubecert is built with it and started by mpirun with R > 1
// ranks): rank r sweeps shard r+1 of R, the ranks send their partial results to rank 0,
// which merges them into exactly the unsplit result (the same code as `tubecert merge`).
#pragma once

#include <optional>
#include <string>

#include "tubecert/control/controllers.h"
#include "tubecert/eval/sweep.h"

namespace tubecert::cli {

/// True when this tubecert was built with MPI.
bool mpi_built();

/// Started by a launcher (mpirun, srun) with several processes: their number and this one's
/// rank, from the launcher's environment (OMPI_COMM_WORLD_SIZE/RANK, PMI_SIZE/RANK); size 1
/// when there is no launcher or it started one process.
struct LaunchedRanks {
  int size = 1, rank = 0;
};
LaunchedRanks launched_ranks();

/// Refuses (InputError, exit 2) a command that does not split its work over ranks when the
/// launcher started several processes: each would run the whole command, print its own report
/// and race the others on --out. Only sweep splits its grid over ranks (and only when built
/// with MPI). The error is raised on every rank; main prints it on rank 0 only.
void refuse_under_launcher(const std::string& command);

/// The sweep: plain eval::run_sweep when not under mpirun (or built without MPI); under
/// mpirun the merged result on rank 0 and nullopt on the other ranks. Throws InputError
/// when --shard is combined with several ranks.
std::optional<eval::SweepResult> mpi_sweep(const control::ControllerSuite& suite, const eval::Grid& grid,
                                           eval::SweepOptions options);

}  // namespace tubecert::cli
