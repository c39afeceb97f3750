// Condensing of the MPC problems of docs/method.md §3 into the QP of qp.h (mpc_problem.h).
#include "tubecert/mpc/mpc_problem.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tubecert::mpc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("MPC problem: " + what); }

template <class M>
void check_finite(const M& x, const std::string& name) {
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      if (!std::isfinite(x(i, j))) fail(fmt::format("{}({}, {}) must be finite, got {}", name, i, j, x(i, j)));
}

void check_shape(const Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols, const std::string& name,
                 const char* why) {
  if (M.rows() != rows || M.cols() != cols)
    fail(fmt::format("{} must be {}x{} ({}), got {}x{}", name, rows, cols, why, M.rows(), M.cols()));
  check_finite(M, name);
}

Eigen::MatrixXd checked_symmetric(const Eigen::MatrixXd& M, const std::string& name, double tol) {
  const double scale = M.cwiseAbs().maxCoeff();
  const double asym = (M - M.transpose()).cwiseAbs().maxCoeff();
  if (asym > tol * scale)
    fail(fmt::format("{} must be symmetric: max |M_ij - M_ji| = {:g} exceeds symmetry_tolerance * max |M_ij| = {:g}",
                     name, asym, tol * scale));
  return 0.5 * (M + M.transpose());
}

void check_rows(const HRows& S, Eigen::Index n, const std::string& name) {
  if (S.A.rows() > 0 || S.b.size() > 0) {
    if (S.A.cols() != n)
      fail(fmt::format("{}.A must have n = {} columns (the state dimension of model.A), got {}x{}", name, n,
                       S.A.rows(), S.A.cols()));
    if (S.b.size() != S.A.rows())
      fail(fmt::format("{}.b must have {} entries (one per row of {}.A), got {}", name, S.A.rows(), name,
                       S.b.size()));
  }
  check_finite(S.A, name + ".A");
  check_finite(S.b, name + ".b");
}

struct Common {
  int n = 0, H = 0;
  Eigen::MatrixXd A, B, Q, P_f;
  double R = 0;
};

Common check_model(const PredictionModel& m, const MpcSets& sets, const MpcProblemOptions& opt) {
  opt.validate();
  Common c;
  if (m.A.rows() < 1 || m.A.cols() != m.A.rows())
    fail(fmt::format("model.A must be square with at least one row, got {}x{}", m.A.rows(), m.A.cols()));
  const Eigen::Index n = m.A.rows();
  check_finite(m.A, "model.A");
  check_shape(m.B, n, 1, "model.B", "n x 1: one input");
  check_shape(m.Q, n, n, "model.Q", "n x n");
  check_shape(m.P_f, n, n, "model.P_f", "n x n");
  if (!std::isfinite(m.R) || !(m.R > 0)) fail(fmt::format("model.R must be finite and > 0, got {}", m.R));
  if (m.horizon < 1) fail(fmt::format("model.horizon must be >= 1, got {}", m.horizon));
  c.n = static_cast<int>(n);
  c.H = m.horizon;
  c.A = m.A;
  c.B = m.B;
  c.Q = checked_symmetric(m.Q, "model.Q", opt.symmetry_tolerance);
  c.P_f = checked_symmetric(m.P_f, "model.P_f", opt.symmetry_tolerance);
  c.R = m.R;
  check_rows(sets.state, n, "sets.state");
  check_rows(sets.terminal, n, "sets.terminal");
  if (std::isnan(sets.v_lo) || sets.v_lo == kInf)
    fail(fmt::format("sets.v_lo must be a number or -inf, got {}", sets.v_lo));
  if (std::isnan(sets.v_hi) || sets.v_hi == -kInf)
    fail(fmt::format("sets.v_hi must be a number or +inf, got {}", sets.v_hi));
  if (sets.v_lo > sets.v_hi)
    fail(fmt::format("sets.v_lo = {} exceeds sets.v_hi = {} (an empty input set)", sets.v_lo, sets.v_hi));
  return c;
}

// Stacked prediction of x̄_0..x̄_H from (x̄0, v): X = Phi x̄0 + Gamma v.
void prediction(const Common& c, Eigen::MatrixXd& Phi, Eigen::MatrixXd& Gamma) {
  const int n = c.n, H = c.H;
  Phi.resize(n * (H + 1), n);
  Gamma = Eigen::MatrixXd::Zero(n * (H + 1), H);
  Phi.topRows(n).setIdentity();
  for (int i = 1; i <= H; ++i) {
    // x̄_i = A x̄_{i-1} + B v_{i-1}
    Phi.middleRows(i * n, n).noalias() = c.A * Phi.middleRows((i - 1) * n, n);
    Gamma.middleRows(i * n, n).noalias() = c.A * Gamma.middleRows((i - 1) * n, n);
    Gamma.block(i * n, i - 1, n, 1) += c.B;
  }
}

// Q̄ = blkdiag(Q, …, Q, P_f) applied blockwise: returns Q̄ M for M with n(H+1) rows.
Eigen::MatrixXd weight(const Common& c, const Eigen::MatrixXd& M) {
  Eigen::MatrixXd out(M.rows(), M.cols());
  for (int i = 0; i <= c.H; ++i)
    out.middleRows(i * c.n, c.n).noalias() = (i < c.H ? c.Q : c.P_f) * M.middleRows(i * c.n, c.n);
  return out;
}

// One condensed row before removal.
struct Row {
  RowOrigin origin;
  Eigen::RowVectorXd c, dx;
  double d0;
};

void add_set_rows(std::vector<Row>& rows, const HRows& S, RowOrigin::Kind kind, int stage,
                  const Eigen::MatrixXd& Zmap, const Eigen::MatrixXd& Xmap, int n) {
  // Set rows a x̄_stage <= b with x̄_stage = Xmap x + Zmap z (the stage's block rows):
  // a Zmap z <= b - a Xmap x.
  for (Eigen::Index r = 0; r < S.A.rows(); ++r) {
    Row row;
    row.origin = {kind, stage, static_cast<int>(r)};
    row.c = S.A.row(r) * Zmap.middleRows(stage * n, n);
    row.dx = -S.A.row(r) * Xmap.middleRows(stage * n, n);
    row.d0 = S.b(r);
    rows.push_back(std::move(row));
  }
}

}  // namespace

const char* to_string(MpcKind kind) {
  switch (kind) {
    case MpcKind::Nominal: return "nominal";
    case MpcKind::Tube: return "tube";
  }
  return "unknown";
}

const char* to_string(TubeForm form) {
  switch (form) {
    case TubeForm::Auto: return "auto";
    case TubeForm::Rows: return "rows";
    case TubeForm::Zonotope: return "zonotope";
  }
  return "unknown";
}

void MpcProblemOptions::validate() const {
  if (!std::isfinite(zonotope_regularisation) || !(zonotope_regularisation > 0))
    throw std::invalid_argument(fmt::format(
        "MpcProblemOptions: zonotope_regularisation must be finite and > 0, got {}", zonotope_regularisation));
  if (!std::isfinite(symmetry_tolerance) || symmetry_tolerance < 0)
    throw std::invalid_argument(fmt::format("MpcProblemOptions: symmetry_tolerance must be finite and >= 0, got {}",
                                            symmetry_tolerance));
  if (tube_form != TubeForm::Auto && tube_form != TubeForm::Rows && tube_form != TubeForm::Zonotope)
    throw std::invalid_argument("MpcProblemOptions: tube_form is not a TubeForm value");
}

namespace {

// The shared tail of both constructors: removal of identically satisfied rows, the Hessian
// definiteness check.
struct Assembled {
  Eigen::MatrixXd C, Dx;
  Eigen::VectorXd d0;
  std::vector<RowOrigin> origins;
  Eigen::Index removed = 0;
};

Assembled assemble(const std::vector<Row>& rows, Eigen::Index nz, Eigen::Index n) {
  Assembled a;
  std::vector<const Row*> kept;
  for (const Row& r : rows) {
    // Exactly 0 <= d0 for every x and z: drop (exact). Anything else stays.
    if ((r.c.array() == 0).all() && (r.dx.array() == 0).all() && r.d0 >= 0) {
      ++a.removed;
      continue;
    }
    kept.push_back(&r);
  }
  const auto m = static_cast<Eigen::Index>(kept.size());
  a.C.resize(m, nz);
  a.Dx.resize(m, n);
  a.d0.resize(m);
  a.origins.reserve(kept.size());
  for (Eigen::Index i = 0; i < m; ++i) {
    a.C.row(i) = kept[i]->c;
    a.Dx.row(i) = kept[i]->dx;
    a.d0(i) = kept[i]->d0;
    a.origins.push_back(kept[i]->origin);
  }
  return a;
}

void check_definite(const Eigen::MatrixXd& H) {
  Eigen::LLT<Eigen::MatrixXd> llt(H);
  if (llt.info() != Eigen::Success)
    fail("the condensed Hessian 2(Psi' Qbar Psi + R I) is not positive definite: model.Q and model.P_f must "
         "be positive semidefinite with the cost strictly convex in the decision variables (for the tube "
         "problem: in x̄0 as well)");
}

}  // namespace

MpcProblem MpcProblem::nominal(const PredictionModel& model, const MpcSets& sets, const MpcProblemOptions& options) {
  const Common c = check_model(model, sets, options);
  const int n = c.n, H = c.H;
  MpcProblem p;
  p.kind_ = MpcKind::Nominal;
  p.form_ = TubeForm::Auto;
  p.n_ = n;
  p.H_ = H;
  p.K_ = Eigen::RowVectorXd::Zero(n);
  p.model_ = model;
  p.model_.Q = c.Q;
  p.model_.P_f = c.P_f;
  p.sets_ = sets;

  Eigen::MatrixXd Phi, Gamma;
  prediction(c, Phi, Gamma);
  p.Phi_ = Phi;
  p.Psi_ = Gamma;
  // J = (Φx + Γv)ᵀQ̄(Φx + Γv) + R vᵀv = ½ vᵀ[2(ΓᵀQ̄Γ + R I)]v + (2ΓᵀQ̄Φ x)ᵀ v + xᵀΦᵀQ̄Φx.
  const Eigen::MatrixXd QG = weight(c, Gamma);
  Eigen::MatrixXd Hqp = 2.0 * (Gamma.transpose() * QG);
  Hqp.diagonal().array() += 2.0 * c.R;
  p.H_qp_ = 0.5 * (Hqp + Hqp.transpose());
  p.Gx_ = 2.0 * (QG.transpose() * Phi);
  const Eigen::MatrixXd M0 = Phi.transpose() * weight(c, Phi);
  p.M0_ = 0.5 * (M0 + M0.transpose());
  check_definite(p.H_qp_);

  // Rows: x̄_i ∈ S_x for i = 1..H (x̄_0 = x is measured, not constrained), x̄_H ∈ S_f (§3).
  std::vector<Row> rows;
  for (int i = 1; i <= H; ++i) add_set_rows(rows, sets.state, RowOrigin::Kind::State, i, Gamma, Phi, n);
  add_set_rows(rows, sets.terminal, RowOrigin::Kind::Terminal, H, Gamma, Phi, n);
  Assembled a = assemble(rows, H, n);
  p.C_ = std::move(a.C);
  p.Dx_ = std::move(a.Dx);
  p.d0_ = std::move(a.d0);
  p.origins_ = std::move(a.origins);
  p.removed_ = a.removed;

  p.lo_ = Eigen::VectorXd::Constant(H, sets.v_lo);
  p.hi_ = Eigen::VectorXd::Constant(H, sets.v_hi);
  p.E_.resize(0, H);
  p.f0_.resize(0);
  p.Fx_.resize(0, n);
  return p;
}

MpcProblem MpcProblem::tube(const PredictionModel& model, const MpcSets& sets, const TubeSet& Z,
                            const Eigen::MatrixXd& K, const MpcProblemOptions& options) {
  const Common c = check_model(model, sets, options);
  const int n = c.n, H = c.H;
  check_shape(K, 1, n, "K", "1 x n: the ancillary gain, u = K x");
  if (!Z.rows && !Z.zonotope) fail("Z must be given as rows (Z.rows) or as a zonotope (Z.zonotope), got neither");
  if (Z.rows) check_rows(*Z.rows, n, "Z.rows");
  if (Z.zonotope) {
    if (Z.zonotope->c.size() != n)
      fail(fmt::format("Z.zonotope.c must have n = {} entries, got {}", n, Z.zonotope->c.size()));
    if (Z.zonotope->G.rows() != n && !(Z.zonotope->G.size() == 0))
      fail(fmt::format("Z.zonotope.G must have n = {} rows, got {}x{}", n, Z.zonotope->G.rows(),
                       Z.zonotope->G.cols()));
    check_finite(Z.zonotope->c, "Z.zonotope.c");
    check_finite(Z.zonotope->G, "Z.zonotope.G");
  }

  // Resolve the form of Z (TubeForm::Auto: fewer constraints, ties to the exact rows).
  TubeForm form = options.tube_form;
  if (form == TubeForm::Rows && !Z.rows) fail("options.tube_form = rows but Z.rows is not given");
  if (form == TubeForm::Zonotope && !Z.zonotope) fail("options.tube_form = zonotope but Z.zonotope is not given");
  if (form == TubeForm::Auto) {
    if (!Z.zonotope) form = TubeForm::Rows;
    else if (!Z.rows) form = TubeForm::Zonotope;
    else form = Z.rows->A.rows() <= n + 2 * Z.zonotope->G.cols() ? TubeForm::Rows : TubeForm::Zonotope;
  }
  const Eigen::Index q = form == TubeForm::Zonotope ? Z.zonotope->G.cols() : 0;
  const Eigen::Index ny = n + H, nz = ny + q;

  MpcProblem p;
  p.kind_ = MpcKind::Tube;
  p.form_ = form;
  p.n_ = n;
  p.H_ = H;
  p.q_ = q;
  p.K_ = K;
  p.model_ = model;
  p.model_.Q = c.Q;
  p.model_.P_f = c.P_f;
  p.sets_ = sets;
  if (form == TubeForm::Rows) p.tube_rows_ = *Z.rows;
  else p.tube_zonotope_ = *Z.zonotope;

  Eigen::MatrixXd Phi, Gamma;
  prediction(c, Phi, Gamma);
  // z = (x̄0, v, λ): X = Ψ z with Ψ = [Φ Γ 0]; the measured x enters only through Z.
  p.Psi_ = Eigen::MatrixXd::Zero(n * (H + 1), nz);
  p.Psi_.leftCols(n) = Phi;
  p.Psi_.middleCols(n, H) = Gamma;
  p.Phi_ = Eigen::MatrixXd::Zero(n * (H + 1), n);
  p.M0_ = Eigen::MatrixXd::Zero(n, n);

  // J = yᵀ(ΨᵀQ̄Ψ + blkdiag(0, R I))y with y = (x̄0, v); g = 0 (§3: the cost does not see x).
  const Eigen::MatrixXd Psi_y = p.Psi_.leftCols(ny);
  Eigen::MatrixXd Hy = 2.0 * (Psi_y.transpose() * weight(c, Psi_y));
  Hy.diagonal().segment(n, H).array() += 2.0 * c.R;
  Hy = 0.5 * (Hy + Hy.transpose());
  check_definite(Hy);
  p.H_qp_ = Eigen::MatrixXd::Zero(nz, nz);
  p.H_qp_.topLeftCorner(ny, ny) = Hy;
  if (form == TubeForm::Zonotope) {
    // λ has no cost; ½ ε ‖λ‖² keeps H positive definite. With J_ε the regularised objective,
    // J(y_ε) + ½ε‖λ_ε‖² <= J(y*) + ½ε‖λ*‖² gives J(y_ε) − J(y*) <= ε q / 2, and the strong
    // convexity of J in y (modulus μ = λ_min(H_y)) over the convex feasible set gives
    // ½ μ ‖y_ε − y*‖² <= J(y_ε) − J(y*), hence ‖y_ε − y*‖ <= sqrt(ε q / μ).
    p.eps_ = options.zonotope_regularisation * Hy.diagonal().maxCoeff();
    p.H_qp_.bottomRightCorner(q, q).diagonal().setConstant(p.eps_);
    const double mu = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Hy, Eigen::EigenvaluesOnly).eigenvalues()(0);
    p.reg_bound_ = mu > 0 ? std::sqrt(p.eps_ * static_cast<double>(q) / mu) : kInf;
  }
  p.Gx_ = Eigen::MatrixXd::Zero(nz, n);

  // Rows: x̄_i ∈ S_x for i = 0..H, x̄_H ∈ S_f, and (rows form) A_Z (x − x̄0) <= b_Z.
  std::vector<Row> rows;
  for (int i = 0; i <= H; ++i) add_set_rows(rows, sets.state, RowOrigin::Kind::State, i, p.Psi_, p.Phi_, n);
  add_set_rows(rows, sets.terminal, RowOrigin::Kind::Terminal, H, p.Psi_, p.Phi_, n);
  if (sets.mixed.A.rows() > 0 || sets.mixed.b.size() > 0) {
    check_rows(sets.mixed, n + 1, "sets.mixed");
    for (int i = 0; i < H; ++i)
      for (Eigen::Index r = 0; r < sets.mixed.A.rows(); ++r) {
        // a_x x̄_i + a_v v_i <= b with x̄_i = Ψ_i z and v_i = z(n + i).
        Row row;
        row.origin = {RowOrigin::Kind::Mixed, i, static_cast<int>(r)};
        row.c = sets.mixed.A.row(r).head(n) * p.Psi_.middleRows(i * n, n);
        row.c(n + i) += sets.mixed.A(r, n);
        row.dx = Eigen::RowVectorXd::Zero(n);
        row.d0 = sets.mixed.b(r);
        rows.push_back(std::move(row));
      }
  }
  if (form == TubeForm::Rows) {
    const HRows& Zr = *Z.rows;
    for (Eigen::Index r = 0; r < Zr.A.rows(); ++r) {
      Row row;
      row.origin = {RowOrigin::Kind::Tube, 0, static_cast<int>(r)};
      row.c = Eigen::RowVectorXd::Zero(nz);
      row.c.head(n) = -Zr.A.row(r);  // −a x̄0 <= b − a x
      row.dx = -Zr.A.row(r);
      row.d0 = Zr.b(r);
      rows.push_back(std::move(row));
    }
  }
  Assembled a = assemble(rows, nz, n);
  p.C_ = std::move(a.C);
  p.Dx_ = std::move(a.Dx);
  p.d0_ = std::move(a.d0);
  p.origins_ = std::move(a.origins);
  p.removed_ = a.removed;

  p.lo_ = Eigen::VectorXd::Constant(nz, -kInf);
  p.hi_ = Eigen::VectorXd::Constant(nz, kInf);
  p.lo_.segment(n, H).setConstant(sets.v_lo);
  p.hi_.segment(n, H).setConstant(sets.v_hi);
  if (sets.box_lo.size() != 0 || sets.box_hi.size() != 0) {
    if (sets.box_lo.size() != n || sets.box_hi.size() != n || !sets.box_lo.allFinite() || !sets.box_hi.allFinite() ||
        (sets.box_lo.array() > sets.box_hi.array()).any())
      throw std::invalid_argument("MpcProblem::tube: box_lo, box_hi must be finite n-vectors with box_lo <= box_hi");
    p.lo_.head(n) = sets.box_lo;
    p.hi_.head(n) = sets.box_hi;
  }
  if (form == TubeForm::Zonotope) {
    // x − x̄0 = c + G λ  ⇔  x̄0 + G λ = x − c,  −1 <= λ <= 1.
    p.lo_.tail(q).setConstant(-1.0);
    p.hi_.tail(q).setConstant(1.0);
    p.E_ = Eigen::MatrixXd::Zero(n, nz);
    p.E_.leftCols(n).setIdentity();
    if (q > 0) p.E_.rightCols(q) = Z.zonotope->G;
    p.f0_ = -Z.zonotope->c;
    p.Fx_ = Eigen::MatrixXd::Identity(n, n);
  } else {
    p.E_.resize(0, nz);
    p.f0_.resize(0);
    p.Fx_.resize(0, n);
  }
  return p;
}

void MpcProblem::check_x(Eigen::Index size, const char* what) const {
  if (size != n_) fail(fmt::format("{} must have n = {} entries (the state dimension), got {}", what, n_, size));
}

void MpcProblem::check_z(Eigen::Index size) const {
  if (size != num_variables())
    fail(fmt::format("z must have num_variables() = {} entries, got {}", num_variables(), size));
}

Qp MpcProblem::make_qp() const {
  Qp qp;
  qp.H = H_qp_;
  qp.C = C_;
  qp.E = E_;
  qp.lo = lo_;
  qp.hi = hi_;
  qp.g = Eigen::VectorXd::Zero(num_variables());
  qp.d = Eigen::VectorXd::Zero(num_rows());
  qp.f = Eigen::VectorXd::Zero(num_equalities());
  return qp;
}

Qp MpcProblem::make_qp(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Qp qp = make_qp();
  fill(x, qp);
  return qp;
}

void MpcProblem::fill(const Eigen::Ref<const Eigen::VectorXd>& x, Qp& qp) const {
  if (qp.g.size() != num_variables()) qp.g.resize(num_variables());
  if (qp.d.size() != num_rows()) qp.d.resize(num_rows());
  if (qp.f.size() != num_equalities()) qp.f.resize(num_equalities());
  fill(x, qp.g, qp.d, qp.f);
}

void MpcProblem::fill(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> g,
                      Eigen::Ref<Eigen::VectorXd> d, Eigen::Ref<Eigen::VectorXd> f) const {
  check_x(x.size(), "x");
  if (g.size() != num_variables())
    fail(fmt::format("g must have num_variables() = {} entries, got {}", num_variables(), g.size()));
  if (d.size() != num_rows()) fail(fmt::format("d must have num_rows() = {} entries, got {}", num_rows(), d.size()));
  if (f.size() != num_equalities())
    fail(fmt::format("f must have num_equalities() = {} entries, got {}", num_equalities(), f.size()));
  // g = G_x x, d = d_0 + D_x x, f = f_0 + F_x x (noalias: no temporaries).
  if (kind_ == MpcKind::Nominal) g.noalias() = Gx_ * x;
  else g.setZero();
  d = d0_;
  d.noalias() += Dx_ * x;
  if (num_equalities() > 0) {
    f = f0_;
    f.noalias() += Fx_ * x;
  }
}

double MpcProblem::objective_constant(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_x(x.size(), "x");
  return x.dot(M0_ * x);
}

double MpcProblem::cost(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_z(z.size());
  check_x(x.size(), "x");
  const Eigen::VectorXd g = Gx_ * x;
  double J = 0.5 * z.dot(H_qp_ * z) + g.dot(z) + objective_constant(x);
  if (q_ > 0) J -= 0.5 * eps_ * z.tail(q_).squaredNorm();
  return J;
}

double MpcProblem::applied_input(const Eigen::Ref<const Eigen::VectorXd>& z,
                                 const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_z(z.size());
  check_x(x.size(), "x");
  const double v0 = z(input_offset());
  if (kind_ == MpcKind::Nominal) return v0;
  // κ(x) = v̄0* + K (x − x̄0*)  (§3, u = K x)
  return v0 + K_.dot(x) - K_.dot(z.head(n_));
}

void MpcProblem::trajectory(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& x,
                            Eigen::Ref<Eigen::MatrixXd> out) const {
  check_z(z.size());
  check_x(x.size(), "x");
  if (out.rows() != n_ || out.cols() != H_ + 1)
    fail(fmt::format("trajectory output must be {}x{} (n x (H+1)), got {}x{}", n_, H_ + 1, out.rows(), out.cols()));
  for (int i = 0; i <= H_; ++i) {
    out.col(i).noalias() = Psi_.middleRows(i * n_, n_) * z;
    out.col(i).noalias() += Phi_.middleRows(i * n_, n_) * x;
  }
}

Eigen::MatrixXd MpcProblem::trajectory(const Eigen::Ref<const Eigen::VectorXd>& z,
                                       const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Eigen::MatrixXd out(n_, H_ + 1);
  trajectory(z, x, out);
  return out;
}

void MpcProblem::decode(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& x,
                        MpcSolution& out) const {
  check_z(z.size());
  check_x(x.size(), "x");
  if (kind_ == MpcKind::Tube) out.xbar0 = z.head(n_);
  else out.xbar0 = x;
  out.v = z.segment(input_offset(), H_);
  out.trajectory.resize(n_, H_ + 1);
  trajectory(z, x, out.trajectory);
  out.applied_input = applied_input(z, x);
}

MpcSolution MpcProblem::decode(const Eigen::Ref<const Eigen::VectorXd>& z,
                               const Eigen::Ref<const Eigen::VectorXd>& x) const {
  MpcSolution s;
  decode(z, x, s);
  return s;
}

}  // namespace tubecert::mpc
