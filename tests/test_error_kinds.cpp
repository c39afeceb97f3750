// The error kinds and their exit statuses: each error type of the library is thrown and mapped
// by the program's own function (src/cli/exit_status.h); a limit must never come out as a
// finding (1), an output that cannot be written never as bad input, whatever the class
// hierarchy or the order of catch clauses. Two runs of the program check the same end to end.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>
#include <new>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <system_error>

#include "cli/exit_status.h"
#include "cli_run.h"
#include "tubecert/error.h"
#include "tubecert/invariance/errors.h"
#include "tubecert/io/output_files.h"
#include "tubecert/limits.h"
#include "tubecert/lti/errors.h"
#include "tubecert/lti/l1_norm.h"
#include "tubecert/problem.h"

using namespace tubecert;
using tubecert::cli::classify_exception;
using tubecert::cli::ErrorOutcome;

namespace {

const char* const kOom = "out of memory (test)";

template <class E>
ErrorOutcome outcome_of(const E& e) {
  return classify_exception(std::make_exception_ptr(e), kOom);
}

const ErrorKind kAllKinds[] = {ErrorKind::BadInput, ErrorKind::Finding, ErrorKind::Limit, ErrorKind::Output,
                               ErrorKind::Internal};

}  // namespace

BOOST_AUTO_TEST_CASE(each_kind_has_its_status_and_name) {
  BOOST_TEST(exit_status(ErrorKind::Finding) == 1);
  BOOST_TEST(exit_status(ErrorKind::BadInput) == 2);
  BOOST_TEST(exit_status(ErrorKind::Output) == 2);
  BOOST_TEST(exit_status(ErrorKind::Limit) == 3);
  BOOST_TEST(exit_status(ErrorKind::Internal) == 3);
  BOOST_TEST(std::string(error_kind_name(ErrorKind::BadInput)) == "bad_input");
  BOOST_TEST(std::string(error_kind_name(ErrorKind::Finding)) == "finding");
  BOOST_TEST(std::string(error_kind_name(ErrorKind::Limit)) == "limit");
  BOOST_TEST(std::string(error_kind_name(ErrorKind::Output)) == "output");
  BOOST_TEST(std::string(error_kind_name(ErrorKind::Internal)) == "internal");
  // Only a finding is 1, and no kind is 0 (an error never passes).
  for (ErrorKind k : kAllKinds) {
    BOOST_TEST((exit_status(k) == 1) == (k == ErrorKind::Finding));
    BOOST_TEST(exit_status(k) != 0);
  }
}

BOOST_AUTO_TEST_CASE(bad_input_is_2_with_its_file_and_key) {
  const ErrorOutcome o = outcome_of(InputError("p.yaml", "plant.A", "a 2x2 matrix", "[1]"));
  BOOST_TEST(o.status == 2);
  BOOST_TEST(o.kind == "bad_input");
  BOOST_TEST(o.prefix == "error: ");
  BOOST_TEST(o.file == "p.yaml");
  BOOST_TEST(o.key == "plant.A");
  BOOST_TEST(o.message == "p.yaml: plant.A: expected a 2x2 matrix, got [1]");
}

BOOST_AUTO_TEST_CASE(an_output_error_is_an_output_not_bad_input) {
  const io::OutputError e("/x/y.json", "--out", "cannot write: No space left on device");
  BOOST_TEST((e.kind() == ErrorKind::Output));
  BOOST_TEST(dynamic_cast<const InputError*>(static_cast<const Error*>(&e)) == nullptr);
  const ErrorOutcome o = outcome_of(e);
  BOOST_TEST(o.status == 2);
  BOOST_TEST(o.kind == "output");
  BOOST_TEST(o.prefix == "error: ");
  BOOST_TEST(o.file == "/x/y.json");
  BOOST_TEST(o.key == "--out");
  // The wording of the message is the one it had as an InputError.
  BOOST_TEST(o.message == "/x/y.json: --out: expected a writable output location, got cannot write: No space left on device");
}

BOOST_AUTO_TEST_CASE(a_finding_is_1) {
  const ErrorOutcome o = outcome_of(InvarianceError("X ⊖ Z is empty"));
  BOOST_TEST(o.status == 1);
  BOOST_TEST(o.kind == "finding");
  BOOST_TEST(o.message == "X ⊖ Z is empty");
}

BOOST_AUTO_TEST_CASE(every_limit_is_3_and_never_1) {
  const ErrorOutcome limits[] = {
      outcome_of(LimitError("the time limit was reached")),
      outcome_of(IterationLimitError("mrpi: s = 1000 terms")),  // was an InvarianceError: a finding
      outcome_of(lti::TapLimitError("not certified within max_terms", 0.99, 0.98, 1e9)),
      outcome_of(std::bad_alloc()),
  };
  for (const ErrorOutcome& o : limits) {
    BOOST_TEST(o.status == 3, o.message);
    BOOST_TEST(o.status != 1, o.message);
    BOOST_TEST(o.kind == "limit", o.message);
    BOOST_TEST(o.prefix == "limit: ");
  }
  BOOST_TEST(limits[3].message == kOom);
}

BOOST_AUTO_TEST_CASE(an_iteration_limit_is_not_caught_as_a_finding) {
  // The old hierarchy made IterationLimitError an InvarianceError: a catch of the finding
  // listed before the limit turned a limit into a finding.
  bool as_finding = false, as_limit = false;
  try {
    throw IterationLimitError("max_invariant_set: 500 steps");
  } catch (const InvarianceError&) {
    as_finding = true;
  } catch (const LimitError&) {
    as_limit = true;
  }
  BOOST_TEST(!as_finding);
  BOOST_TEST(as_limit);
}

BOOST_AUTO_TEST_CASE(internal_failures_are_3) {
  const ErrorOutcome internal[] = {
      outcome_of(lti::CertificationError("the contraction could not be certified")),
      outcome_of(lti::RiccatiError("dlqr: no stabilising gain found")),
      outcome_of(lti::UnstableError("A is not Schur stable")),  // a std::domain_error, outside Error
      outcome_of(std::runtime_error("something else")),
      outcome_of(std::logic_error("a broken invariant")),
  };
  for (const ErrorOutcome& o : internal) {
    BOOST_TEST(o.status == 3, o.message);
    BOOST_TEST(o.kind == "internal", o.message);
    BOOST_TEST(o.prefix == "internal error: ");
  }
}

BOOST_AUTO_TEST_CASE(a_path_the_system_refuses_is_bad_input) {
  const ErrorOutcome o = outcome_of(std::filesystem::filesystem_error(
      "stat", std::filesystem::path("/a/b"), std::make_error_code(std::errc::filename_too_long)));
  BOOST_TEST(o.status == 2);
  BOOST_TEST(o.kind == "bad_input");
  BOOST_TEST(o.file == "/a/b");
  BOOST_TEST(o.message.rfind("/a/b: ", 0) == 0u, o.message);
}

// ---- through the program ---------------------------------------------------------------

namespace {
const std::string kRef = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";
}

BOOST_AUTO_TEST_CASE(the_program_ends_an_iteration_limit_with_3) {
  const tubecert_test::CliRun r = tubecert_test::run_cli("--json --max-mrpi-terms 1 sets " + kRef);
  BOOST_TEST(r.status == 3, r.out);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  BOOST_TEST(j["error"]["kind"] == "limit");
  BOOST_TEST(j["exit_status"] == 3);
}

BOOST_AUTO_TEST_CASE(the_program_ends_an_unwritable_output_with_2_as_an_output_error) {
  const std::filesystem::path d = tubecert_test::fresh_temp_dir("error_kinds", "output");
  std::ofstream(d / "plain") << "a regular file, not a directory";
  const tubecert_test::CliRun r = tubecert_test::run_cli("--json --out " + (d / "plain" / "sub").string() + " bounds " + kRef);
  BOOST_TEST(r.status == 2, r.out);
  // The command's own object is not printed past a failed write: the error object is the last one.
  const std::string tail = r.out.substr(r.out.rfind("{\n  \"error\""));
  const nlohmann::json j = nlohmann::json::parse(tail);
  BOOST_TEST(j["error"]["kind"] == "output");
  BOOST_TEST(j["error"]["key"] == "--out");
  BOOST_TEST(j["exit_status"] == 2);
}
