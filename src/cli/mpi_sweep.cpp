// The sweep under MPI (cli/mpi_sweep.h).
#include "cli/mpi_sweep.h"

#include <algorithm>
#include <stdexcept>
#include <utility>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli/exit_status.h"
#include "cli/memory_guard.h"
#include "tubecert/io/sweep_report.h"
#include "tubecert/problem.h"

#ifdef TUBECERT_HAVE_MPI
#include <mpi.h>
#endif

namespace tubecert::cli {

namespace {
int env_int(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return -1;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return *end == '\0' && x >= 0 && x <= 1 << 30 ? static_cast<int>(x) : -1;
}
}  // namespace

LaunchedRanks launched_ranks() {
  LaunchedRanks r;
  for (const auto& [size, rank] : {std::pair{"OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"},
                                   std::pair{"PMI_SIZE", "PMI_RANK"}}) {
    const int s = env_int(size);
    if (s > 1) {
      r.size = s;
      r.rank = std::max(0, env_int(rank));
      break;
    }
  }
  return r;
}

void refuse_under_launcher(const std::string& command) {
  const LaunchedRanks r = launched_ranks();
  if (r.size <= 1 || (command == "sweep" && mpi_built())) return;
  const std::string why =
      command == "sweep"
          ? "this tubecert was built without MPI, so every rank would sweep the whole grid (build with MPI, or "
            "split the grid with --shard i/N and `tubecert merge`)"
          : "only sweep splits its work over MPI ranks; every rank would run the whole command and the ranks "
            "would race on --out (run it without mpirun, or with one process)";
  throw InputError("", "mpirun", "one process for `" + command + "`: " + why,
                   std::to_string(r.size) + " processes");
}

#ifdef TUBECERT_HAVE_MPI

bool mpi_built() { return true; }

namespace {

// Started by a launcher (mpirun / srun): only then is MPI initialised at all.
bool under_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

std::optional<eval::SweepResult> mpi_sweep(const control::ControllerSuite& suite, const eval::Grid& grid,
                                           eval::SweepOptions options) {
  if (!under_launcher()) return eval::run_sweep(suite, grid, options);
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  // A library that exports stub MPI functions (sequential MUMPS does: MPI_Comm_rank always 0)
  // would make every rank sweep alone or as rank 0; the launcher's own variables tell.
  const char* env_rank = std::getenv("OMPI_COMM_WORLD_RANK");
  const char* env_size = std::getenv("OMPI_COMM_WORLD_SIZE");
  if ((env_rank && std::atoi(env_rank) != rank) || (env_size && std::atoi(env_size) != size)) {
    MPI_Finalize();
    throw std::runtime_error("MPI says rank " + std::to_string(rank) + " of " + std::to_string(size) + ", the launcher " +
                             (env_rank ? env_rank : "?") + " of " + (env_size ? env_size : "?") +
                             ": another library's MPI functions shadow OpenMPI's (check the link order)");
  }
  if (size == 1) {
    MPI_Finalize();
    return eval::run_sweep(suite, grid, options);
  }
  if (options.shard.count > 1) {
    MPI_Finalize();
    throw InputError("", "--shard", "no --shard under mpirun with several ranks (the ranks are the shards)",
                     std::to_string(options.shard.index + 1) + "/" + std::to_string(options.shard.count));
  }
  options.shard = eval::Shard{rank, size};
  if (rank != 0) options.progress = {};
  // A rank that fails must not leave the others waiting in the gather below: abort them all.
  eval::SweepResult part;
  try {
    part = eval::run_sweep(suite, grid, options);
  } catch (const std::exception&) {  // its status and wording as in main (cli/exit_status.h)
    const ErrorOutcome o = classify_exception(std::current_exception(), out_of_memory_message());
    std::string what = o.prefix;  // "internal error: " -> "internal error on MPI rank r: "
    if (what.size() >= 2 && what.compare(what.size() - 2, 2, ": ") == 0) what.resize(what.size() - 2);
    std::fprintf(stderr, "tubecert: %s on MPI rank %d: %s\n", what.c_str(), rank, o.message.c_str());
    MPI_Abort(MPI_COMM_WORLD, o.status);
  }
  const std::string text = io::sweep_points_json(part, "");
  // Rank 0 gathers the texts: their lengths first, then the bytes.
  const int len = static_cast<int>(text.size());
  std::vector<int> lens(rank == 0 ? size : 0), offsets(rank == 0 ? size : 0);
  MPI_Gather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  if (rank == 0) {
    long total = 0;
    for (int r = 0; r < size; ++r) {
      offsets[r] = static_cast<int>(total);
      total += lens[r];
    }
    all.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(text.data(), len, MPI_CHAR, all.data(), lens.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  MPI_Finalize();
  if (rank != 0) return std::nullopt;
  std::vector<eval::SweepResult> parts;
  for (int r = 0; r < size; ++r) {
    std::string fp;
    parts.push_back(io::sweep_from_json(all.substr(offsets[r], lens[r]), "rank " + std::to_string(r), &fp));
  }
  eval::SweepResult merged = eval::merge_shards(std::move(parts));
  merged.seconds = part.seconds;
  return merged;
}

#else

bool mpi_built() { return false; }

std::optional<eval::SweepResult> mpi_sweep(const control::ControllerSuite& suite, const eval::Grid& grid,
                                           eval::SweepOptions options) {
  return eval::run_sweep(suite, grid, options);
}

#endif

}  // namespace tubecert::cli
