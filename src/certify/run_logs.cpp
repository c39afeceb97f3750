// Run logs certified against a tube model (docs/check-run.md): what `tubecert check-run` and
// the run-log lines of certify share.
#include "tubecert/certify/run_logs.h"

#include "tubecert/io/problem_file.h"

namespace tubecert::certify {

io::CheckRunReport LoggedRun::report() const {
  io::CheckRunReport r;
  r.log_file = log_path;
  r.file = &file;
  r.model = model;
  r.model_source = model_source;
  r.v_note = v_note;
  r.result = result ? &*result : nullptr;
  r.finding = finding;
  r.plant_input_in_tube = plant_input_in_tube;
  return r;
}

namespace {

// "rmpc", "rmpc_l1" from the spellings a log may use (RMPC-L1, rmpc-l1, ...); "" otherwise.
std::string model_key(const std::string& text) {
  std::string s;
  for (char c : text) s += c == '-' ? '_' : static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  if (s == "rmpc_ℓ1") s = "rmpc_l1";
  return s == "rmpc" || s == "rmpc_l1" ? s : "";
}

bool zero(const QVector& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (v(i) != 0) return false;
  return true;
}

}  // namespace

LoggedRun read_logged_run(const Problem& p, const std::string& log_path, const std::string& model) {
  LoggedRun run;
  run.log_path = log_path;
  io::RunLogReadOptions ro;
  ro.n = p.n();
  ro.problem_file = p.source_file;
  if (!p.source_file.empty()) ro.sample_time = io::read_sample_time(p.source_file);
  run.file = io::read_run_log(log_path, ro);
  sim::RunLog& log = run.file.log;
  if (!model.empty()) {
    run.model = model;
    run.model_source = "--model";
  } else if (!log.model.empty()) {
    run.model = model_key(log.model);
    if (run.model.empty())
      throw InputError(log_path, "model", "rmpc or rmpc_l1 (the log's own \"model:\")", log.model);
    run.model_source = "the log";
  } else {
    run.model = "rmpc";
    run.model_source = "the default";
  }
  // Without v: v = u + k_mᵀx for model rmpc, which is u itself (exactly) when k_m = 0. With the
  // ℓ1 layer v is its reference r, which the plant input does not determine.
  if (!log.has_v()) {
    if (run.model == "rmpc" && zero(p.k_m)) {
      log.v = log.u;
      run.v_note = "the log has no v column: v(k) = u(k) (model rmpc with k_m = 0, so u = −k_mᵀx + v = v)";
    } else {
      throw InputError(log_path, run.file.format == "csv" ? "header" : "columns",
                       run.model == "rmpc_l1"
                           ? "a column v (the outer signal, the reference r of the l1 layer: model rmpc_l1's w(k) "
                             "needs it, and the plant input u does not give it)"
                           : "a column v (the outer signal: with k_m != 0 it differs from the plant input u)",
                       "no column v");
    }
  }
  return run;
}

void certify_logged_run(LoggedRun& run, const Problem& p, const design::Design& d,
                        const design::ModelSets& sets, const control::ControllerSuite& suite) {
  const bool l1 = run.model == "rmpc_l1";
  const control::ControllerKind kind = l1 ? control::ControllerKind::RmpcL1 : control::ControllerKind::Rmpc;
  const design::TubeSets& ts = sets[control::model_of(kind)];
  const design::TubeModel& tm = l1 ? d.rmpc_l1 : d.rmpc;
  run.plant_input_in_tube =
      tm.plant_input.has_value() || (!l1 && zero(p.k_m) && p.V.lo >= p.U.lo && p.V.hi <= p.U.hi);
  if (!ts.fits() || !suite.available(kind)) {
    run.finding = ts.fits() ? suite.unavailable_reason(kind) : ts.failure;
    return;
  }
  sim::CheckRunOptions o;
  o.sets = &ts.sets;
  o.k_m = p.k_m;
  run.result = sim::check_run_log(suite.spec(kind), run.file.log, o);
}

}  // namespace tubecert::certify
