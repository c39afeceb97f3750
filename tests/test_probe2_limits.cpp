// The second hostile-input probe (issue 24), items 1-5, 12 and 14: limits that end a run with
// exit 3 and a message naming the stage (never an abort), validation that is bounded, counts
// refused up front, SIGPIPE and launchers, YAML tags and --out paths. The probe's inputs are
// in tests/data/probe2/limits_*.yaml. docs/reliability.md "Second probe (issue 24)" lists them.
#include <boost/test/unit_test.hpp>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "cli_run.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/limits.h"

using tubecert_test::Outcome;
using tubecert_test::run_err;
using tubecert_test::run_shell;

namespace {

const std::string kSource = TUBECERT_SOURCE_DIR;
const std::string kRef = kSource + "/examples/reference.yaml";
const std::string kProbe = kSource + "/tests/data/probe2/";

std::filesystem::path fresh_dir(const std::string& name) { return tubecert_test::fresh_temp_dir("test_probe2_limits", name); }

// A copy of `source` (the reference example by default) with the text `from` replaced by `to`,
// written as <name>.yaml; returns its path.
std::string with_line(const std::string& from, const std::string& to, const std::string& name,
                      const std::string& source = kRef) {
  std::string text = tubecert_test::read_file(source);
  const auto at = text.find(from);
  BOOST_REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  const auto dir = std::filesystem::temp_directory_path() / "tubecert_probe2_files";
  std::filesystem::create_directories(dir);
  const auto path = dir / (name + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

std::string fmt_limit(int mib) { return "--memory-limit " + std::to_string(mib / 1024.0); }

}  // namespace

// The test and the program share CMAKE_CXX_FLAGS: AddressSanitizer cannot run under an
// address-space limit (docs/reliability.md "Sanitizers").
#if defined(__SANITIZE_ADDRESS__)
#define TUBECERT_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TUBECERT_TEST_ASAN 1
#endif
#endif

// Item 1. Before: at some limits (which ones depends on the address-space layout; 0.07 GiB was
// one) GMP's own allocation failure aborted, "GNU MP: Cannot reallocate memory", status 134.
BOOST_AUTO_TEST_CASE(every_memory_limit_ends_with_a_result_or_the_out_of_memory_message) {
#ifdef TUBECERT_TEST_ASAN
  BOOST_TEST_MESSAGE("AddressSanitizer build: --memory-limit cannot be honoured; not scanned");
#else
  const std::string file = kProbe + "limits_three_state_h40.yaml";
  const auto out = fresh_dir("oom_scan");
  int limited = 0;
  for (int mib = 64; mib <= 2048; mib += mib < 128 ? 2 : mib) {
    const Outcome o = run_err(fmt_limit(mib) + " --out " + (out / "x").string() + " sets " + file);
    BOOST_TEST_CONTEXT(mib << " MiB: " << o.err) {
      BOOST_TEST((o.status == 0 || o.status == 3));
      if (o.status == 3) {
        ++limited;
        BOOST_TEST(contains(o.err, "out of memory (--memory-limit reached); nothing was written"));
        BOOST_TEST(!std::filesystem::exists(out / "x"));
      }
      BOOST_TEST(!contains(o.err, "GNU MP"));
    }
    std::filesystem::remove_all(out / "x");
  }
  BOOST_TEST(limited > 0);  // the scan reaches the limit somewhere (else it proves nothing)
#endif
}

// Item 2. Before: minutes of exact linear algebra before any limit, under --time-limit 5.
BOOST_AUTO_TEST_CASE(validation_is_bounded_by_the_state_cap_and_the_expanded_size) {
  Outcome o = run_err("--time-limit 5 bounds " + kProbe + "limits_n150_diagonal.yaml");
  BOOST_TEST(o.status == 2);
  BOOST_TEST(contains(o.err, "plant.A: expected at most 12 states"), o.err);
  BOOST_TEST(contains(o.err, "got n = 150"), o.err);
  o = run_err("--time-limit 5 bounds " + kProbe + "limits_n2000_aliases.yaml");
  BOOST_TEST(o.status == 2);
  BOOST_TEST(contains(o.err, "with its aliases expanded"), o.err);
}

// Item 3. Before: the sweep's runs never read the clock (a fine grid ran to its end), and the
// (M21b) experiment did not either.
BOOST_AUTO_TEST_CASE(the_time_limit_names_the_stage_that_was_running) {
  // 5 s: the design and the sets before the sweep take about 1 s on a loaded 2-core machine.
  Outcome o = run_err("--time-limit 5 sweep " + kRef + " --grid-step 0.005 --controllers MPC");
  BOOST_TEST(o.status == 3);
  BOOST_TEST(contains(o.err, "the time limit of 5 s was reached in the sweep's runs at grid point"), o.err);
  BOOST_TEST(contains(o.err, "a coarser grid step"), o.err);
  // The experiment of a 7-state chain: 2 · 128 · 256 scenarios, here of 20000 steps each.
  o = run_err("--time-limit 2 sets " + with_line("  N: 15", "  N: 20000", "chain_long", kProbe + "limits_chain7.yaml"));
  BOOST_TEST(o.status == 3);
  BOOST_TEST(contains(o.err, "in the (M21b) experiment at run"), o.err);
  BOOST_TEST(contains(o.err, "disturbance.W_l1"), o.err);
}

// Item 4. Before: the hull of many points was checked against --max-facets only once built
// (a 7-state sweep passed 6 GiB inside it).
BOOST_AUTO_TEST_CASE(a_hull_that_grows_past_max_facets_stops_while_it_is_built) {
  std::mt19937 rng(24);
  std::uniform_int_distribution<int> coordinate(-1000, 1000);
  tubecert::QMatrix V(300, 7);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (Eigen::Index j = 0; j < V.cols(); ++j) V(i, j) = coordinate(rng);
  const tubecert::SizeLimits saved = tubecert::size_limits();
  tubecert::SizeLimits small = saved;
  small.max_facets = 500;
  tubecert::set_size_limits(small);
  bool stopped = false;
  try {
    (void)tubecert::Polytope::from_vertices(V).num_facets();
  } catch (const tubecert::LimitError& e) {
    stopped = contains(e.what(), "being built (quickhull") && contains(e.what(), "max_facets = 500");
    BOOST_TEST_MESSAGE(e.what());
  }
  tubecert::set_size_limits(saved);
  BOOST_TEST(stopped);
}

// Item 4, counts. Before: each was accepted and allocated (2.9 GB to 3.7 GB) or ran on.
BOOST_AUTO_TEST_CASE(counts_that_would_exhaust_the_machine_are_refused_up_front) {
  struct Case {
    std::string args, names;
  };
  const Case cases[] = {
      // 2·10⁷ words a target: 714285 candidates of 2n + 1 + 15 + 8 = 28 words (was 1333333 of 15 steps,
      // which left 2·10⁷ candidates, 2.16 GB, at --adv-steps 1).
      {"disturbance " + kRef + " --screen 100000000", "--screen: expected at most 714285 candidates per target at 15 steps"},
      {"disturbance " + kRef + " --no-random --adv-steps 1 --screen 20000000", "at most 1428571 candidates per target at 1 steps"},
      {"proofs-check " + kRef + " --random-parameters 2000000000", "expected at most 1000000 scenarios"},
      {"proofs-check " + kRef + " --random-x0 1000 --random-references 1000", "expected at most 1000000 scenarios"},
      {"bounds " + with_line("  N: 15 ", "  N: 2000000000 ", "n_huge"), "mpc.N: expected an integer from 1 to 200000"},
      {"bounds " + with_line("  H: 9 ", "  H: 100000 ", "h_huge"), "mpc.H: expected an integer from 1 to 1000"},
      {"bounds " + with_line("ball_sides: 32 ", "ball_sides: 10000000 ", "sides"),
       "evaluation.ball_sides: expected an integer from 3 to 4096"},
  };
  for (const Case& c : cases) {
    const Outcome o = run_err("--time-limit 20 " + c.args);
    BOOST_TEST(o.status == 2, c.args);
    BOOST_TEST(contains(o.err, c.names), o.err);
  }
}

// Item 5. Before: the run died of SIGPIPE and left its staged temporary and --out directories.
BOOST_AUTO_TEST_CASE(a_closed_pipe_cleans_up_like_the_other_signals) {
  const auto root = fresh_dir("pipe");
  const std::string cmd = "bash -c '" + std::string(TUBECERT_CLI) + " --out " + (root / "new" / "dir").string() +
                          " sets " + kRef + " 2>" + (root / "err.txt").string() +
                          " | true; echo ${PIPESTATUS[0]}'";
  const auto r = run_shell(cmd);
  BOOST_TEST(std::stoi(r.out) == 141, r.out);
  BOOST_TEST(!std::filesystem::exists(root / "new"));
  BOOST_TEST(contains(tubecert_test::read_file((root / "err.txt").string()), "(SIGPIPE): nothing was written"));
}

// Item 12. Before: every rank ran the whole command and printed its report.
BOOST_AUTO_TEST_CASE(commands_that_do_not_split_over_ranks_are_refused_under_a_launcher) {
  Outcome o = run_err("bounds " + kRef + "");
  BOOST_TEST(o.status == 0);
  const std::string env0 = "OMPI_COMM_WORLD_SIZE=3 OMPI_COMM_WORLD_RANK=0 ";
  auto r = run_shell(env0 + TUBECERT_CLI + " bounds " + kRef + " 2>&1");
  BOOST_TEST(r.status == 2);
  BOOST_TEST(contains(r.out, "mpirun: expected one process for `bounds`"), r.out);
  r = run_shell("OMPI_COMM_WORLD_SIZE=3 OMPI_COMM_WORLD_RANK=2 " + std::string(TUBECERT_CLI) + " bounds " + kRef +
                " 2>&1");
  BOOST_TEST(r.status == 2);
  BOOST_TEST(r.out.empty(), r.out);  // one message, from rank 0
#ifdef TUBECERT_MPIEXEC
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  r = run_shell(std::string(TUBECERT_MPIEXEC) + " -n 2 --oversubscribe " + TUBECERT_CLI + " --json bounds " + kRef +
                " 2>/dev/null");
  BOOST_TEST(r.status == 2);
  BOOST_TEST(r.out.find("\"exit_status\"") == r.out.rfind("\"exit_status\""), r.out);  // one JSON object
#endif
}

// Item 14. Before: the tags were ignored, and o/x stayed behind.
BOOST_AUTO_TEST_CASE(yaml_tags_must_agree_and_out_paths_are_normalised_below_what_exists) {
  Outcome o = run_err("bounds " + with_line("  R: 0.055 ", "  R: !!str 0.055 ", "tag_str"));
  BOOST_TEST(o.status == 2);
  BOOST_TEST(contains(o.err, "mpc.R: expected no YAML tag, or one that agrees with the value (!!int or !!float), "
                             "got the tag !!str"),
             o.err);
  o = run_err("bounds " + with_line("  b: [0.5, 0.5]", "  b: !!map [0.5, 0.5]", "tag_map"));
  BOOST_TEST(o.status == 2);
  BOOST_TEST(contains(o.err, "plant.b: expected no YAML tag"), o.err);
  BOOST_TEST(run_err("bounds " + with_line("  R: 0.055 ", "  R: !!float 0.055 ", "tag_float")).status == 0);
  const auto root = fresh_dir("dotdot");
  BOOST_TEST(run_err("--out " + (root / "o" / "x" / ".." / "y").string() + " bounds " + kRef).status == 0);
  BOOST_TEST(std::filesystem::exists(root / "o" / "y" / "bounds.json"));
  BOOST_TEST(!std::filesystem::exists(root / "o" / "x"));
}

// Item 14. Before: exit 0, "holds", with gamma0* = inf and every bound null in the JSON.
BOOST_AUTO_TEST_CASE(an_infinite_bound_is_a_finding) {
  const Outcome o = run_err("bounds " + kRef + " --r-inf 1e308");
  BOOST_TEST(o.status == 1);
  BOOST_TEST(contains(o.err, "exceed the range of double"), o.err);
  BOOST_TEST(run_err("bounds " + kRef + " --r-inf 5").status == 0);
}

// Item 14. Before: mrpi_epsilon 1e-300 was accepted and ran past 100 s (s = 344 exact mRPI
// terms), bounded only by --time-limit. Now ε has a floor: 2^-52 times the half-width r of the
// largest cube about the origin inside X (reference: r = 2, 4.44e-16), refused at validation.
BOOST_AUTO_TEST_CASE(an_mrpi_epsilon_below_the_floor_is_refused_naming_the_floor) {
  const std::string tiny = with_line("mrpi_epsilon: 5e-5", "mrpi_epsilon: 1e-300", "eps_1e-300");
  Outcome o = run_err("sets " + tiny);
  BOOST_TEST(o.status == 2);
  BOOST_TEST(contains(o.err, tiny + ": mpc.mrpi_epsilon: expected a number at least 4.44e-16 = 2^-52 · 2,"), o.err);
  BOOST_TEST(contains(o.err, "got 1e-300"), o.err);
  // --json: the error object names the key.
  const tubecert_test::CliRun j = tubecert_test::run_cli("sets " + tiny + " --json");
  BOOST_TEST(j.status == 2);
  BOOST_TEST(contains(j.out, "\"key\": \"mpc.mrpi_epsilon\""), j.out);
  BOOST_TEST(contains(j.out, "\"kind\": \"bad_input\""), j.out);
  // The floor is exact: 2^-52 · 2 = 4.440892098500626e-16 (4.4408920985e-16 is just below it, 4.4409e-16 above).
  o = run_err("bounds " + with_line("mrpi_epsilon: 5e-5", "mrpi_epsilon: 4.4408920985e-16", "eps_below"));
  BOOST_TEST(o.status == 2, o.err);
  BOOST_TEST(contains(o.err, "mpc.mrpi_epsilon"), o.err);
  o = run_err("bounds " + with_line("mrpi_epsilon: 5e-5", "mrpi_epsilon: 4.4409e-16", "eps_above"));
  BOOST_TEST(o.status == 0, o.err);
  // A non-box X: stabilised_km's |x1 + x2| <= 5 gives r = 5/2 (the floor 5.55e-16).
  o = run_err("bounds " + with_line("  H: 6", "  H: 6\n  mrpi_epsilon: 5e-16", "stabilised_eps",
                                     kSource + "/examples/stabilised_km.yaml"));
  BOOST_TEST(o.status == 2);
  BOOST_TEST(contains(o.err, "at least 5.55e-16 = 2^-52 · 2.5,"), o.err);
  // The floor scales with X: the reference in units 1e-8 (ε = 5e-13, X's cube 2e-8) runs.
  BOOST_TEST(tubecert_test::run_cli("bounds " + kProbe + "units_scaled_1e-8.yaml").status == 0);
}

// Items 2 and 3 at the state cap. Before: `bounds --time-limit 5` ran 237 s (the exact
// vertices of X, a 12-D box, and the check of their face lattice never read the clock).
BOOST_AUTO_TEST_CASE(the_vertices_of_a_12_state_box_are_under_the_time_limit) {
  const Outcome o = run_err("--time-limit 3 bounds " + kProbe + "limits_diag12.yaml");
  BOOST_TEST(o.status == 3);
  // At 3 s a normal build is in the face-lattice check (which did not read the clock before: the
  // run then ended minutes later, in a later stage); a sanitized build, slower, is still in the
  // hull itself, which always read it.
  BOOST_TEST((contains(o.err, "the time limit of 3 s was reached in the check of an exact hull's face lattice") ||
              contains(o.err, "the time limit of 3 s was reached in an exact convex hull in R^12")),
             o.err);
  BOOST_TEST(contains(o.err, "in bounds: the vertices of X for (M12)"), o.err);
}

// Item 4, merge. Before: parts were parsed whole whatever their size (the 1 GiB part cap
// admitted about 25 GB of JSON tree). Two sparse 1 GiB files stand for the parts: refused
// before a byte is read.
BOOST_AUTO_TEST_CASE(merge_refuses_parts_that_cannot_fit_in_memory) {
  const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (memory > 48.0 * 1073741824.0) {
    BOOST_TEST_MESSAGE("more than 48 GiB of memory: two 1 GiB parts may fit; not checked");
    return;
  }
  const auto dir = fresh_dir("merge_big");
  for (const char* name : {"a.json", "b.json"}) {
    std::ofstream(dir / name).close();
    std::filesystem::resize_file(dir / name, std::uintmax_t{1} << 30);  // sparse: no disk used
  }
  const Outcome o = run_err("merge " + kRef + " " + (dir / "a.json").string() + " " + (dir / "b.json").string());
  BOOST_TEST(o.status == 2);
  BOOST_TEST(contains(o.err, "parts: expected partial results that merge can hold in this machine's"), o.err);
  std::filesystem::remove_all(dir);
}
