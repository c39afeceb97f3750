// Problem-file reader (docs/problem-file.md). yaml-cpp stays inside this file.
//
// Structure: a small set of readers, each taking a YAML node and its key path, returning
// exact data or throwing InputError with that path. Every mapping is checked against its
// list of allowed keys first, so a typo never passes silently.
#include "tubecert/io/problem_file.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <limits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <vector>

#include "tubecert/io/tune_section.h"
#include "tubecert/io/user_number.h"

namespace tubecert::io {

namespace {

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& expected,
                         const std::string& got) const {
    throw InputError(file_, path, expected, got);
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string index(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

  /// How a node looks, for the "got" part of a message.
  static std::string describe(const YAML::Node& node) {
    if (!node.IsDefined() || node.IsNull()) return "nothing (null)";
    if (node.IsScalar()) return "\"" + node.Scalar() + "\"";
    const std::size_t k = node.size();
    if (node.IsSequence()) return "a list of " + std::to_string(k) + (k == 1 ? " item" : " items");
    if (node.IsMap()) return "a mapping with " + std::to_string(k) + (k == 1 ? " key" : " keys");
    return "an unrecognised YAML node";
  }

  static std::string list(std::initializer_list<const char*> keys) {
    std::string s;
    for (const char* k : keys) s += (s.empty() ? "" : ", ") + std::string(k);
    return s;
  }

  /// " (did you mean \"k\"?)" for the allowed key k nearest to `key` in edit distance, when
  /// it is a plausible typo (at most 2 edits, or a third of the key's length); "" otherwise.
  static std::string did_you_mean(const std::string& key, std::initializer_list<const char*> allowed) {
    auto distance = [](const std::string& a, const std::string& b) {
      std::vector<std::size_t> row(b.size() + 1);
      for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
      for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
          const std::size_t up = row[j];
          const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) == std::tolower(static_cast<unsigned char>(b[j - 1]));
          row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (same ? 0 : 1)});
          diag = up;
        }
      }
      return row[b.size()];
    };
    const char* best = nullptr;
    std::size_t best_d = 0;
    for (const char* a : allowed) {
      const std::size_t d = distance(key, a);
      if (!best || d < best_d) best = a, best_d = d;
    }
    if (!best || best_d > std::max<std::size_t>(2, key.size() / 3)) return "";
    return std::string(" (did you mean \"") + best + "\"?)";
  }

  /// A YAML tag that contradicts what the key holds (`R: !!str 0.055`, `b: !!map [..]`) is an
  /// error, not ignored. yaml-cpp reports "?" for a plain untagged node and "!" for a quoted
  /// scalar; a tag written in the file comes as its full name.
  enum class Kind { Number, Text, Sequence, Mapping };
  void check_tag(const YAML::Node& node, const std::string& path, Kind kind) const {
    const std::string& tag = node.Tag();
    if (tag == "?" || (tag == "!" && (kind == Kind::Number || kind == Kind::Text))) return;
    const std::string base = "tag:yaml.org,2002:";
    const char* agree = kind == Kind::Number     ? "!!int or !!float"
                        : kind == Kind::Text     ? "!!str"
                        : kind == Kind::Sequence ? "!!seq"
                                                 : "!!map";
    if (kind == Kind::Number && (tag == base + "int" || tag == base + "float")) return;
    if (kind == Kind::Text && tag == base + "str") return;
    if (kind == Kind::Sequence && tag == base + "seq") return;
    if (kind == Kind::Mapping && tag == base + "map") return;
    const std::string shown = tag.rfind(base, 0) == 0 ? "!!" + tag.substr(base.size()) : tag;
    fail(path, std::string("no YAML tag, or one that agrees with the value (") + agree + ")",
         "the tag " + printable(shown, 60));
  }

  /// `node` must be a mapping whose keys are scalars from `allowed`, each once.
  void mapping(const YAML::Node& node, const std::string& path,
               std::initializer_list<const char*> allowed) const {
    if (!node.IsMap()) fail(path, "a mapping with keys from {" + list(allowed) + "}", describe(node));
    check_tag(node, path, Kind::Mapping);
    std::vector<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) fail(path, "plain keys", "a non-scalar key");
      const std::string key = it->first.Scalar();
      bool ok = false;
      for (const char* a : allowed) ok = ok || key == a;
      if (!ok)
        fail(join(path, key), "one of the keys {" + list(allowed) + "}",
             "unknown key \"" + key + "\"" + did_you_mean(key, allowed));
      for (const auto& s : seen)
        if (s == key) fail(join(path, key), "each key at most once", "\"" + key + "\" twice");
      seen.push_back(key);
    }
  }

  /// The value of `key` in a checked mapping, or an undefined node.
  static YAML::Node child(const YAML::Node& map, const std::string& key) {
    for (auto it = map.begin(); it != map.end(); ++it)
      if (it->first.Scalar() == key) return it->second;
    return YAML::Node(YAML::NodeType::Undefined);
  }
  static bool has(const YAML::Node& map, const std::string& key) { return child(map, key).IsDefined(); }

  YAML::Node required(const YAML::Node& map, const std::string& path, const std::string& key,
                      const std::string& what) const {
    YAML::Node c = child(map, key);
    if (!c.IsDefined()) fail(join(path, key), what + " (this key is required)", "nothing: the key is missing");
    return c;
  }

  // ---- scalars ----------------------------------------------------------------------------

  Rational number(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) fail(path, "a number", describe(node));
    check_tag(node, path, Kind::Number);
    const UserNumber u = read_user_number(node.Scalar());  // the rule of io/user_number.h
    if (!u.value)
      fail(path, u.expected,
           node.Scalar().size() > kMaxNumberChars ? std::to_string(node.Scalar().size()) + " characters"
                                                   : describe(node));
    return *u.value;
  }

  int integer(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) fail(path, "an integer", describe(node));
    check_tag(node, path, Kind::Number);
    auto q = parse_decimal(node.Scalar());
    if (!q || q->get_den() != 1) fail(path, "an integer", describe(node));
    const mpz_class& z = q->get_num();
    if (z > INT_MAX || z < INT_MIN) fail(path, "an integer of moderate size", describe(node));
    return static_cast<int>(z.get_si());
  }

  std::string text(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) fail(path, "a text scalar", describe(node));
    check_tag(node, path, Kind::Text);
    return node.Scalar();
  }

  // ---- lists ------------------------------------------------------------------------------

  QVector vector(const YAML::Node& node, const std::string& path) const {
    if (!node.IsSequence()) fail(path, "a list of numbers", describe(node));
    if (node.size() == 0) fail(path, "a non-empty list of numbers", "an empty list");
    check_tag(node, path, Kind::Sequence);
    QVector v(static_cast<Eigen::Index>(node.size()));
    for (std::size_t i = 0; i < node.size(); ++i) v(static_cast<Eigen::Index>(i)) = number(node[i], index(path, i));
    return v;
  }

  /// A vector, or for 1-D data also a bare number (read as a vector of length 1).
  QVector vector_or_number(const YAML::Node& node, const std::string& path) const {
    if (node.IsScalar()) return QVector::Constant(1, number(node, path));
    return vector(node, path);
  }

  QMatrix matrix(const YAML::Node& node, const std::string& path) const {
    if (!node.IsSequence()) fail(path, "a matrix (a list of rows, each a list of numbers)", describe(node));
    if (node.size() == 0) fail(path, "a non-empty matrix", "an empty list");
    check_tag(node, path, Kind::Sequence);
    const std::size_t rows = node.size();
    std::size_t cols = 0;
    for (std::size_t i = 0; i < rows; ++i) {
      const YAML::Node row = node[i];
      if (!row.IsSequence()) fail(index(path, i), "a row (a list of numbers)", describe(row));
      if (row.size() == 0) fail(index(path, i), "a non-empty row", "an empty list");
      check_tag(row, index(path, i), Kind::Sequence);
      if (i == 0) cols = row.size();
      if (row.size() != cols)
        fail(index(path, i), "a row of length " + std::to_string(cols) + " like row 0",
             "length " + std::to_string(row.size()));
    }
    QMatrix M(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    for (std::size_t i = 0; i < rows; ++i)
      for (std::size_t j = 0; j < cols; ++j)
        M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            number(node[i][j], index(index(path, i), j));
    return M;
  }

  /// A weight matrix: a matrix, {diag: [..]}, or the word `identity` (then n×n).
  QMatrix weight(const YAML::Node& node, const std::string& path, Eigen::Index n) const {
    if (node.IsScalar() && node.Scalar() == "identity") return QMatrix::Identity(n, n);
    if (node.IsMap()) {
      mapping(node, path, {"diag"});
      QVector d = vector(required(node, path, "diag", "the diagonal entries"), join(path, "diag"));
      QMatrix M = QMatrix::Zero(d.size(), d.size());
      for (Eigen::Index i = 0; i < d.size(); ++i) M(i, i) = d(i);
      return M;
    }
    if (!node.IsSequence()) fail(path, "a matrix, {diag: [...]} or identity", describe(node));
    return matrix(node, path);
  }

  // ---- sets -------------------------------------------------------------------------------

  /// The box form of a set: {box: {lo, hi}} or {lo, hi}. Returns the path of the lo/hi map.
  struct BoxNodes {
    YAML::Node lo, hi;
    std::string path;
  };
  BoxNodes box_nodes(const YAML::Node& node, const std::string& path) const {
    YAML::Node m = node;
    std::string p = path;
    if (has(node, "box")) {
      if (node.size() != 1) fail(path, "either box: {lo, hi} alone, or lo and hi, or A and b", "box mixed with other keys");
      p = join(path, "box");
      m = child(node, "box");
      mapping(m, p, {"lo", "hi"});
    }
    return {required(m, p, "lo", "the lower bounds"), required(m, p, "hi", "the upper bounds"), p};
  }

  enum class Form { Box, Halfspaces };
  Form set_form(const YAML::Node& node, const std::string& path) const {
    mapping(node, path, {"box", "lo", "hi", "A", "b"});
    const bool box = has(node, "box") || has(node, "lo") || has(node, "hi");
    const bool hs = has(node, "A") || has(node, "b");
    if (box == hs)
      fail(path, "a set given as box: {lo, hi}, as lo and hi, or as A and b (A x <= b)",
           box ? "a mix of box and A/b keys" : "an empty mapping");
    return box ? Form::Box : Form::Halfspaces;
  }

  /// A polytope in R^n (n = number of states): box or {A, b} meaning A x <= b.
  HalfspaceSet polytope(const YAML::Node& node, const std::string& path, Eigen::Index n) const {
    const std::string want = "a vector of length " + std::to_string(n) + " (one entry per state)";
    if (set_form(node, path) == Form::Box) {
      BoxNodes bn = box_nodes(node, path);
      QVector lo = vector(bn.lo, join(bn.path, "lo")), hi = vector(bn.hi, join(bn.path, "hi"));
      if (lo.size() != n) fail(join(bn.path, "lo"), want, "length " + std::to_string(lo.size()));
      if (hi.size() != n) fail(join(bn.path, "hi"), want, "length " + std::to_string(hi.size()));
      for (Eigen::Index i = 0; i < lo.size(); ++i)
        if (lo(i) > hi(i))
          fail(index(join(bn.path, "lo"), static_cast<std::size_t>(i)),
               "lo <= hi (a non-empty box)",
               "lo = " + to_decimal_string(lo(i), 10) + " > hi = " + to_decimal_string(hi(i), 10));
      return HalfspaceSet::from_box(lo, hi);
    }
    HalfspaceSet s;
    s.A = matrix(required(node, path, "A", "the normals (rows of A in A x <= b)"), join(path, "A"));
    if (s.A.cols() != n)
      fail(join(path, "A"), "a matrix with " + std::to_string(n) + " columns (one per state)",
           std::to_string(s.A.cols()) + " columns");
    s.b = vector(required(node, path, "b", "the right-hand side b of A x <= b"), join(path, "b"));
    if (s.b.size() != s.A.rows())
      fail(join(path, "b"), "a vector with one entry per row of A (" + std::to_string(s.A.rows()) + ")",
           "length " + std::to_string(s.b.size()));
    return s;
  }

  /// A scalar set (input bounds): box/lo-hi with numbers or length-1 lists, or {A, b} with
  /// A a column (a list of numbers or a list of 1-element rows). Converted exactly.
  Interval interval(const YAML::Node& node, const std::string& path) const {
    if (set_form(node, path) == Form::Box) {
      BoxNodes bn = box_nodes(node, path);
      QVector lo = vector_or_number(bn.lo, join(bn.path, "lo"));
      QVector hi = vector_or_number(bn.hi, join(bn.path, "hi"));
      if (lo.size() != 1) fail(join(bn.path, "lo"), "a single number (one input)", "length " + std::to_string(lo.size()));
      if (hi.size() != 1) fail(join(bn.path, "hi"), "a single number (one input)", "length " + std::to_string(hi.size()));
      if (lo(0) > hi(0))
        fail(join(bn.path, "lo"), "lo <= hi (a non-empty interval)",
             "lo = " + to_decimal_string(lo(0), 10) + " > hi = " + to_decimal_string(hi(0), 10));
      return {lo(0), hi(0)};
    }
    const YAML::Node an = required(node, path, "A", "the coefficients a_i of a_i u <= b_i");
    const std::string apath = join(path, "A");
    QVector a;
    if (an.IsSequence() && an.size() > 0 && an[0].IsSequence()) {
      QMatrix M = matrix(an, apath);
      if (M.cols() != 1) fail(apath, "a single column (one input)", std::to_string(M.cols()) + " columns");
      a = M.col(0);
    } else {
      a = vector(an, apath);
    }
    QVector b = vector(required(node, path, "b", "the right-hand side b"), join(path, "b"));
    if (b.size() != a.size())
      fail(join(path, "b"), "one entry per row of A (" + std::to_string(a.size()) + ")", "length " + std::to_string(b.size()));
    std::optional<Rational> lo, hi;
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      if (a(i) == 0) {
        if (b(i) < 0) fail(path, "a non-empty interval", "row " + std::to_string(i) + " reads 0 <= " + to_decimal_string(b(i), 10));
        continue;
      }
      const Rational bound = b(i) / a(i);
      if (a(i) > 0) {
        if (!hi || bound < *hi) hi = bound;
      } else {
        if (!lo || bound > *lo) lo = bound;
      }
    }
    if (!lo || !hi) fail(path, "a bounded interval", std::string("no ") + (lo ? "upper" : "lower") + " bound");
    if (*lo > *hi)
      fail(path, "a non-empty interval", "the rows give lo = " + to_decimal_string(*lo, 10) + " > hi = " + to_decimal_string(*hi, 10));
    return {*lo, *hi};
  }

  // ---- sections ---------------------------------------------------------------------------

  FilterSpec filter(const YAML::Node& node, const std::string& path) const {
    mapping(node, path, {"first_order", "state_space"});
    if (node.size() != 1) fail(path, "exactly one of first_order, state_space", describe(node));
    if (has(node, "first_order")) {
      const std::string p = join(path, "first_order");
      YAML::Node f = child(node, "first_order");
      mapping(f, p, {"omega"});
      return FilterSpec::first_order(number(required(f, p, "omega", "the filter bandwidth ω (M7)"), join(p, "omega")));
    }
    const std::string p = join(path, "state_space");
    YAML::Node f = child(node, "state_space");
    mapping(f, p, {"A", "b", "c", "d"});
    FilterSpec s;
    s.kind = FilterSpec::Kind::StateSpace;
    s.Ac = matrix(required(f, p, "A", "the filter matrix A_c"), join(p, "A"));
    s.bc = vector(required(f, p, "b", "the filter input vector b_c"), join(p, "b"));
    s.cc = vector(required(f, p, "c", "the filter output vector c_c"), join(p, "c"));
    s.dc = has(f, "d") ? number(child(f, "d"), join(p, "d")) : Rational(0);
    return s;
  }

  Problem problem(const YAML::Node& root) const {
    Problem p;
    p.source_file = file_;
    if (!root.IsDefined() || root.IsNull()) fail("", "a problem file (a YAML mapping)", "an empty document");
    mapping(root, "", {"name", "plant", "constraints", "uncertainty", "l1", "mpc", "evaluation", "disturbance", "tune"});

    p.name = has(root, "name") ? text(child(root, "name"), "name")
                               : std::filesystem::path(file_).stem().string();

    // plant (M1), (M3)
    {
      const std::string s = "plant";
      YAML::Node m = required(root, "", s, "the plant section");
      mapping(m, s, {"A", "b", "c", "k_m", "sample_time"});
      p.A = matrix(required(m, s, "A", "the state matrix A"), join(s, "A"));
      // n comes from A; later shapes are checked against it, so A must be square first.
      if (p.A.rows() != p.A.cols())
        fail(join(s, "A"), "a square matrix (n×n, n = number of states)",
             "a " + std::to_string(p.A.rows()) + "×" + std::to_string(p.A.cols()) + " matrix");
      if (p.A.rows() > kMaxStates)  // before any other entry is read
        fail(join(s, "A"),
             "at most " + std::to_string(kMaxStates) + " states (the toolkit's limit: docs/problem-file.md)",
             "n = " + std::to_string(p.A.rows()));
      p.b = vector(required(m, s, "b", "the input vector b"), join(s, "b"));
      if (has(m, "c")) p.c = vector(child(m, "c"), join(s, "c"));
      if (has(m, "k_m")) p.k_m = vector(child(m, "k_m"), join(s, "k_m"));
      // The sampling period in seconds: only check-run reads it (logs with timestamps,
      // io/run_log_file.h), so it is checked here and not kept in the Problem.
      if (has(m, "sample_time") && number(child(m, "sample_time"), join(s, "sample_time")) <= 0)
        fail(join(s, "sample_time"), "a positive number (the sample time in seconds)",
             describe(child(m, "sample_time")));
    }
    const Eigen::Index n = p.A.rows();

    // constraints
    std::optional<Interval> V;
    {
      const std::string s = "constraints";
      YAML::Node m = required(root, "", s, "the constraints section");
      mapping(m, s, {"X", "U", "V"});
      p.X = polytope(required(m, s, "X", "the state constraint set X"), join(s, "X"), n);
      p.U = interval(required(m, s, "U", "the input constraint set U"), join(s, "U"));
      if (has(m, "V")) V = interval(child(m, "V"), join(s, "V"));
    }

    // uncertainty (M2)
    {
      const std::string s = "uncertainty";
      YAML::Node m = required(root, "", s, "the uncertainty section");
      mapping(m, s, {"theta", "xi", "theta_true", "xi_true"});
      {
        const std::string t = join(s, "theta");
        YAML::Node th = required(m, s, "theta", "the parameter box Θ");
        mapping(th, t, {"box", "lo", "hi"});
        BoxNodes bn = box_nodes(th, t);
        p.theta_lo = vector(bn.lo, join(bn.path, "lo"));
        p.theta_hi = vector(bn.hi, join(bn.path, "hi"));
      }
      {
        const std::string t = join(s, "xi");
        YAML::Node xi = required(m, s, "xi", "the interval Ξ");
        mapping(xi, t, {"box", "lo", "hi"});
        BoxNodes bn = box_nodes(xi, t);
        QVector lo = vector_or_number(bn.lo, join(bn.path, "lo")), hi = vector_or_number(bn.hi, join(bn.path, "hi"));
        if (lo.size() != 1) fail(join(bn.path, "lo"), "a single number", "length " + std::to_string(lo.size()));
        if (hi.size() != 1) fail(join(bn.path, "hi"), "a single number", "length " + std::to_string(hi.size()));
        p.Xi = {lo(0), hi(0)};
      }
      p.theta_true = vector(required(m, s, "theta_true", "the true θ used in simulations"), join(s, "theta_true"));
      p.xi_true = number(required(m, s, "xi_true", "the true ξ used in simulations"), join(s, "xi_true"));
    }

    // ℓ1 layer
    {
      const std::string s = "l1";
      YAML::Node m = required(root, "", s, "the l1 section");
      mapping(m, s, {"filter", "rho_hat0", "lyapunov_R", "cbar"});
      p.filter = filter(required(m, s, "filter", "the filter C(z)"), join(s, "filter"));
      if (has(m, "rho_hat0")) p.rho_hat0 = vector(child(m, "rho_hat0"), join(s, "rho_hat0"));
      if (has(m, "lyapunov_R")) p.lyap_R = weight(child(m, "lyapunov_R"), join(s, "lyapunov_R"), n);
      if (has(m, "cbar")) p.cbar = vector(child(m, "cbar"), join(s, "cbar"));
    }

    // MPC layer
    if (has(root, "mpc")) {
      const std::string s = "mpc";
      YAML::Node m = child(root, s);
      mapping(m, s, {"Q", "R", "N", "H", "mrpi_epsilon"});
      if (has(m, "Q")) p.Q = weight(child(m, "Q"), join(s, "Q"), n);
      if (has(m, "R")) p.R = number(child(m, "R"), join(s, "R"));
      if (has(m, "N")) p.N = integer(child(m, "N"), join(s, "N"));
      if (has(m, "H")) p.H = integer(child(m, "H"), join(s, "H"));
      if (has(m, "mrpi_epsilon")) p.mrpi_epsilon = number(child(m, "mrpi_epsilon"), join(s, "mrpi_epsilon"));
    }

    // evaluation
    if (has(root, "evaluation")) {
      const std::string s = "evaluation";
      YAML::Node m = child(root, s);
      mapping(m, s, {"grid_step", "sublevels", "ball_sides", "trajectory_x0"});
      if (has(m, "grid_step")) p.grid_step = number(child(m, "grid_step"), join(s, "grid_step"));
      if (has(m, "sublevels")) {
        QVector z = vector(child(m, "sublevels"), join(s, "sublevels"));
        p.sublevels.assign(z.data(), z.data() + z.size());
      }
      if (has(m, "ball_sides")) p.ball_sides = integer(child(m, "ball_sides"), join(s, "ball_sides"));
      if (has(m, "trajectory_x0")) p.trajectory_x0 = vector(child(m, "trajectory_x0"), join(s, "trajectory_x0"));
    }

    // disturbance (M21)
    std::optional<Rational> r_max;
    if (has(root, "disturbance")) {
      const std::string s = "disturbance";
      YAML::Node m = child(root, s);
      mapping(m, s, {"r_max", "W", "W_l1", "E_u"});
      if (has(m, "r_max")) r_max = number(child(m, "r_max"), join(s, "r_max"));
      if (has(m, "W")) p.W_given = polytope(child(m, "W"), join(s, "W"), n);
      if (has(m, "W_l1")) p.W_l1_given = polytope(child(m, "W_l1"), join(s, "W_l1"), n);
      if (has(m, "E_u")) p.E_u_given = interval(child(m, "E_u"), join(s, "E_u"));
    }

    // Defaults for what was absent, then the values the file gave for V and r_max (set
    // after fill_defaults so that an explicit, invalid [0, 0] or 0 is reported, not replaced).
    fill_defaults(p);
    if (V) p.V = *V;
    if (r_max) p.r_max = *r_max;
    else if (V) p.r_max = V->max_abs();  // the default follows the file's V (fill_defaults saw V = U)
    validate_problem(p);
    // The tune: section is read by `tubecert tune` (tune()); every command checks its form so
    // that a typo in it is an error wherever the file is used.
    if (has(root, "tune")) (void)tune(root, n);
    return p;
  }

  /// The `tune:` section (io/tune_section.h; docs/problem-file.md "tune"), for n states.
  TuneSection tune(const YAML::Node& root, Eigen::Index n) const {
    TuneSection t;
    if (!has(root, "tune")) return t;
    t.present = true;
    const std::string s = "tune";
    YAML::Node m = child(root, s);
    mapping(m, s, {"vary", "objective", "model", "budget", "seed"});
    if (has(m, "vary")) {
      const std::string vp = join(s, "vary");
      YAML::Node v = child(m, "vary");
      if (!v.IsMap()) fail(vp, "a mapping from problem-file keys to ranges {lo, hi}", describe(v));
      check_tag(v, vp, Kind::Mapping);
      if (v.size() == 0) fail(vp, "at least one key with its range {lo, hi}", "an empty mapping");
      for (auto it = v.begin(); it != v.end(); ++it) {
        if (!it->first.IsScalar()) fail(vp, "plain keys", "a non-scalar key");
        const std::string kt = it->first.Scalar();
        const std::string kp = join(vp, kt);
        const std::optional<TuneKey> key = parse_tune_key(kt);
        if (!key)
          fail(kp, "a key the search can vary (" + tune_key_list() + ")", "unknown key \"" + printable(kt, 60) + "\"");
        for (const TuneRange& o : t.vary)
          if (o.key == *key) fail(kp, "each key at most once", key->name() + " twice");
        mapping(it->second, kp, {"lo", "hi", "scale"});
        TuneRange r;
        r.key = *key;
        r.lo = number(required(it->second, kp, "lo", "the lower end of the range"), join(kp, "lo"));
        r.hi = number(required(it->second, kp, "hi", "the upper end of the range"), join(kp, "hi"));
        if (has(it->second, "scale")) {
          const std::string sc = text(child(it->second, "scale"), join(kp, "scale"));
          if (sc == "lin" || sc == "linear") r.scale = TuneScale::Linear;
          else if (sc == "log") r.scale = TuneScale::Log;
          else fail(join(kp, "scale"), "lin or log", describe(child(it->second, "scale")));
        }
        check_tune_range(r, n, file_, kp);
        t.vary.push_back(r);
      }
    }
    if (has(m, "objective")) {
      const std::string op = join(s, "objective");
      YAML::Node o = child(m, "objective");
      std::vector<std::pair<std::string, std::string>> names;  // (name, key path)
      if (o.IsSequence()) {
        check_tag(o, op, Kind::Sequence);
        if (o.size() < 1 || o.size() > 2) fail(op, "one objective or a list of two (the Pareto front)", describe(o));
        for (std::size_t i = 0; i < o.size(); ++i) names.emplace_back(text(o[i], index(op, i)), index(op, i));
      } else {
        names.emplace_back(text(o, op), op);
      }
      std::string known;
      for (const std::string& k : tune_objective_names()) known += (known.empty() ? "" : ", ") + k;
      for (const auto& [name, where] : names) {
        bool ok = false;
        for (const std::string& k : tune_objective_names()) ok = ok || k == name;
        if (!ok) fail(where, "one of the objectives {" + known + "}", "\"" + printable(name, 60) + "\"");
        for (const std::string& prev : t.objectives)
          if (prev == name) fail(where, "two different objectives", "\"" + name + "\" twice");
        t.objectives.push_back(name);
      }
    }
    if (has(m, "model")) {
      const std::string mk = text(child(m, "model"), join(s, "model"));
      if (mk != "rmpc" && mk != "rmpc_l1") fail(join(s, "model"), "rmpc or rmpc_l1", describe(child(m, "model")));
      t.model = mk;
    }
    if (has(m, "budget")) {
      const int b = integer(child(m, "budget"), join(s, "budget"));
      if (b < 1 || b > 100000) fail(join(s, "budget"), "an integer from 1 to 100000 (candidates to evaluate)", describe(child(m, "budget")));
      t.budget = b;
    }
    if (has(m, "seed")) {
      const int sd = integer(child(m, "seed"), join(s, "seed"));
      if (sd < 0) fail(join(s, "seed"), "a non-negative integer", describe(child(m, "seed")));
      t.seed = sd;
    }
    return t;
  }

 private:
  std::string file_;
};

}  // namespace

namespace {

// The byte offset of the first byte that is not part of well-formed UTF-8 (RFC 3629: no
// overlong forms, no surrogates, at most U+10FFFF), or npos.
std::size_t first_invalid_utf8(const std::string& s) {
  const auto* b = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = b[i];
    std::size_t len = 0;
    unsigned min = 0, cp = 0;
    if (c < 0x80) { ++i; continue; }
    if ((c & 0xE0) == 0xC0) len = 2, min = 0x80, cp = c & 0x1F;
    else if ((c & 0xF0) == 0xE0) len = 3, min = 0x800, cp = c & 0x0F;
    else if ((c & 0xF8) == 0xF0) len = 4, min = 0x10000, cp = c & 0x07;
    else return i;
    if (i + len > n) return i;
    for (std::size_t k = 1; k < len; ++k) {
      if ((b[i + k] & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (b[i + k] & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
    i += len;
  }
  return std::string::npos;
}

// Records where each document starts and ignores everything else (document counting).
class DocumentStarts final : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

namespace {
// Whether the tree under `root`, every alias expanded, has at most `budget` bytes: each scalar
// counts its length and one separator, each sequence or mapping one byte. Walked with an
// explicit stack (a chain of aliases nests as deep as it likes) and stopped as soon as the
// budget is spent, so the walk itself costs at most `budget` steps.
bool expanded_size_within(const YAML::Node& root, std::size_t budget) {
  std::vector<YAML::Node> stack{root};
  while (!stack.empty()) {
    const YAML::Node node = stack.back();
    stack.pop_back();
    const std::size_t cost = node.IsScalar() ? node.Scalar().size() + 1 : 1;
    if (cost > budget) return false;
    budget -= cost;
    if (node.IsSequence()) {
      for (const YAML::Node& c : node) stack.push_back(c);
    } else if (node.IsMap()) {
      for (const auto& kv : node) {
        stack.push_back(kv.first);
        stack.push_back(kv.second);
      }
    }
    if (stack.size() > budget) return false;  // each waiting node costs at least one byte
  }
  return true;
}
}  // namespace

namespace {
// The YAML document of a problem file, checked (UTF-8, one document, the expanded-size cap).
YAML::Node load_root(const std::string& yaml_text, const std::string& file_name) {
  // Every byte is untrusted: the text must be UTF-8 (reports and JSON carry its strings) and
  // hold one YAML document (a second one, even a broken one, would otherwise be ignored).
  if (const std::size_t bad = first_invalid_utf8(yaml_text); bad != std::string::npos)
    throw InputError(file_name, "(document)", "UTF-8 text",
                     "a byte sequence that is not UTF-8 at byte offset " + std::to_string(bad));
  YAML::Node root;
  try {
    // Count the documents (at most three: a second one is an error anyway, and a third that
    // starts where the second did shows the parser stalling) instead of
    // YAML::LoadAll, which never returns on some inputs (a stray "," at the start of a line:
    // yaml-cpp 0.7 then reports an empty document again and again without reading on; found
    // by tests/fuzz/fuzz_problem_file, upstream jbeder/yaml-cpp#1040).
    std::istringstream in(yaml_text);
    YAML::Parser parser(in);
    DocumentStarts events;
    int documents = 0;
    while (documents < 3 && parser.HandleNextDocument(events)) ++documents;
    if (documents > 1) {
      const auto& st = events.starts;
      if (st.size() >= 2 && st[st.size() - 1].pos == st[st.size() - 2].pos)
        throw InputError(file_name,
                         "line " + std::to_string(st.back().line + 1) + ", column " + std::to_string(st.back().column + 1),
                         "valid YAML", "text the YAML parser cannot read past (a stray ',' or similar)");
      throw InputError(file_name, "(document)", "one YAML document", "two or more documents");
    }
    root = YAML::Load(yaml_text);
    // An alias repeats a node without repeating its text: a 50 KB file whose rows are aliases
    // of one long row is a matrix of millions of entries. The document as expanded counts
    // against the file-size cap.
    if (!expanded_size_within(root, kMaxProblemFileBytes))
      throw InputError(file_name, "(document)",
                       "at most " + std::to_string(kMaxProblemFileBytes) +
                           " bytes of YAML with its aliases expanded (the file-size cap)",
                       "more: its aliases repeat large nodes");
  } catch (const YAML::Exception& e) {
    const std::string where = e.mark.is_null() ? std::string("(document)")
                                               : "line " + std::to_string(e.mark.line + 1) + ", column " +
                                                     std::to_string(e.mark.column + 1);
    throw InputError(file_name, where, "valid YAML", e.msg);
  }
  return root;
}
}  // namespace

Problem parse_problem(const std::string& yaml_text, const std::string& file_name) {
  const YAML::Node root = load_root(yaml_text, file_name);
  return Reader(file_name).problem(root);
}

ProblemWithTune parse_problem_with_tune(const std::string& yaml_text, const std::string& file_name) {
  const YAML::Node root = load_root(yaml_text, file_name);
  const Reader reader(file_name);
  ProblemWithTune r{reader.problem(root), {}};
  r.tune = reader.tune(root, r.problem.n());
  return r;
}

ProblemWithTune load_problem_with_tune(const std::string& path) {
  return parse_problem_with_tune(read_input_file(path, kMaxProblemFileBytes, "problem file"), path);
}

std::string read_input_file(const std::string& path, std::size_t max_bytes, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec) throw InputError(path, "", "a readable " + what, ec.message());
  if (!fs::is_regular_file(st)) {
    const char* kind = fs::is_directory(st) ? "a directory"
                       : fs::is_fifo(st)     ? "a FIFO (named pipe)"
                       : fs::is_character_file(st) || fs::is_block_file(st) ? "a device"
                       : fs::is_socket(st)                                  ? "a socket"
                                                                            : "not a regular file";
    throw InputError(path, "", "a regular file as the " + what, kind);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "a readable " + what, std::strerror(errno));
  // In chunks, at most max_bytes + 1 bytes: a larger file is refused without reading it all
  // (and a small one costs no buffer of the cap's size).
  std::string text;
  char chunk[1 << 16];
  while (text.size() <= max_bytes && in.read(chunk, sizeof chunk).gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (!in) break;
  }
  if (in.bad()) throw InputError(path, "", "a readable " + what, "a read error");
  if (text.size() > max_bytes)
    throw InputError(path, "", "a " + what + " of at most " + std::to_string(max_bytes) + " bytes", "a larger file");
  return text;
}

Problem load_problem(const std::string& path) {
  return parse_problem(read_input_file(path, kMaxProblemFileBytes, "problem file"), path);
}

}  // namespace tubecert::io
