// The adversarial search's derivative machinery: the exact gradient of one target through the
// ℓ1 loop (forward sensitivities) and a projected L-BFGS maximiser for boxes. Neither needs
// Ipopt or a lock, so the local searches of different targets run in parallel.
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include "eval/disturbance_internal.h"

namespace tubecert::eval::detail {

// ---- forward sensitivities -------------------------------------------------------------------

LoopGradient::LoopGradient(const DisturbanceSetup& setup, int k)
    : setup_(setup), k_(k), n_(setup.n()), m_(setup.design.filter.order()), dim_(2 * setup.n() + 2 + k) {
  if (k < 0) throw std::invalid_argument("LoopGradient: k must be >= 0");
  const auto n = static_cast<std::size_t>(n_), m = static_cast<std::size_t>(m_), d = static_cast<std::size_t>(dim_);
  x_.resize(n), xp_.resize(n), xn_.resize(n), rho_.resize(n + 1), s_.resize(m), sn_.resize(m);
  Dx_.resize(n * d), Dxp_.resize(n * d), Dxn_.resize(n * d), Drho_.resize((n + 1) * d), Ds_.resize(m * d);
  Dsn_.resize(m * d), Dua_.resize(d), Duap_.resize(d), Dv_.resize(d), Deta_.resize(d);
  Dg_.resize(d), Dm_.resize(d);
  const auto T = static_cast<std::size_t>(k) + 2;
  hx_.resize(T * n), hrho_.resize(T * (n + 1)), hg_.resize(T), hq_.resize(T), hpass_.resize(T * (n + 1));
  ax_.resize(T * n), aua_.resize(T), arho_.resize(T * (n + 1)), as_.resize(T * m);
}

// ---- reverse mode ------------------------------------------------------------------------------

double LoopGradient::evaluate(const double* z, int component, double sign, double* grad) {
  if (!grad) return evaluate_forward(z, component, sign, nullptr);
  const Eigen::Index n = n_, m = m_, d = dim_;
  const int K = k_;
  const adaptive::L1Design& D = setup_.design;
  const adaptive::Filter& C = D.filter;
  const Eigen::MatrixXd& A = setup_.A;
  const Eigen::MatrixXd& Am = D.A_m;
  const double bb = D.b.squaredNorm();
  const Eigen::Index i_xi = n;
  auto i_r = [n](int t) { return 2 * n + 1 + t; };
  const Eigen::Index N1 = n + 1;
  // Forward, recording x(t) (t = 0..k+1), ρ̂(t) after the update of step t, g(t), q(t) and
  // which components of Π passed (not clipped).
  double* X = hx_.data();
  double* R = hrho_.data();
  for (Eigen::Index i = 0; i < n; ++i) X[i] = z[n + 1 + i];
  for (Eigen::Index i = 0; i <= n; ++i) R[i] = D.rho_hat0(i);
  std::fill(s_.begin(), s_.end(), 0.0);
  double ua_prev = 0, ua = 0;
  auto fail = [&]() {
    std::fill(grad, grad + d, 0.0);
    return -std::numeric_limits<double>::infinity();
  };
  for (int t = 0; t <= K; ++t) {
    const double r = z[i_r(t)];
    const double* x = X + t * n;
    double* rho = R + t * N1;
    if (t > 0) {
      const double* xp = X + (t - 1) * n;
      const double* rp = R + (t - 1) * N1;
      double e = 0, eta_prev = 0, q = 1;
      for (Eigen::Index i = 0; i < n; ++i) {
        double amx = 0;
        for (Eigen::Index j = 0; j < n; ++j) amx += Am(i, j) * xp[j];
        const double di = x[i] - amx - D.b(i) * ua_prev;
        e += (D.b(i) / bb) * di;
        eta_prev += rp[i] * xp[i];
        q += xp[i] * xp[i];
      }
      eta_prev += rp[n];
      e -= eta_prev;
      const double g = e / q;
      hg_[t] = g, hq_[t] = q;
      for (Eigen::Index i = 0; i <= n; ++i) {
        const double phi = i < n ? xp[i] : 1.0;
        const double pre = rp[i] + phi * g;
        const double lo = D.rho_lo(i), hi = D.rho_hi(i);
        hpass_[t * N1 + i] = (pre >= lo && pre <= hi) && lo != hi;
        rho[i] = std::clamp(pre, lo, hi);
      }
    }
    double eta = 0;
    for (Eigen::Index i = 0; i < n; ++i) eta += rho[i] * x[i];
    eta += rho[n];
    const double v = D.k_g * r - eta;
    double cs = 0;
    for (Eigen::Index i = 0; i < m; ++i) cs += C.cc()(i) * s_[i];
    ua = cs + C.dc() * v;
    for (Eigen::Index i = 0; i < m; ++i) {
      double a = 0;
      for (Eigen::Index j = 0; j < m; ++j) a += C.Ac()(i, j) * s_[j];
      sn_[i] = a + C.bc()(i) * v;
    }
    std::swap(s_, sn_);
    if (t == K && component == n) break;  // e_u(k) needs no x(k+1)
    double kx = 0, tx = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      kx += D.k_m(i) * x[i];
      tx += z[i] * x[i];
    }
    const double mm = (-kx + ua) + tx + z[i_xi];
    double* xn = X + (t + 1) * n;
    for (Eigen::Index i = 0; i < n; ++i) {
      double ax = 0;
      for (Eigen::Index j = 0; j < n; ++j) ax += A(i, j) * x[j];
      xn[i] = ax + D.b(i) * mm;
      if (!std::isfinite(xn[i])) return fail();
    }
    ua_prev = ua;
  }
  double f = 0;
  std::fill(grad, grad + d, 0.0);
  std::fill(ax_.begin(), ax_.end(), 0.0);
  std::fill(aua_.begin(), aua_.end(), 0.0);
  std::fill(arho_.begin(), arho_.end(), 0.0);
  std::fill(as_.begin(), as_.end(), 0.0);
  const double rk = z[i_r(K)];
  if (component == n) {
    f = sign * (ua - D.k_g * rk);
    aua_[K] += sign;
    grad[i_r(K)] -= sign * D.k_g;
  } else {
    const Eigen::Index i = component;
    const double* xk = X + K * n;
    double ideal = 0;
    for (Eigen::Index j = 0; j < n; ++j) ideal += Am(i, j) * xk[j];
    ideal += D.b_l1(i) * rk;
    f = sign * (X[(K + 1) * n + i] - ideal);
    ax_[(K + 1) * n + i] += sign;
    for (Eigen::Index j = 0; j < n; ++j) ax_[K * n + j] -= sign * Am(i, j);
    grad[i_r(K)] -= sign * D.b_l1(i);
  }
  if (!std::isfinite(f)) return fail();
  // Reverse: step t's operations in the opposite order, t = k … 0.
  for (int t = K; t >= 0; --t) {
    const double* x = X + t * n;
    const double* rho = R + t * N1;
    double* ax = ax_.data() + t * n;
    const double* axn = ax_.data() + (t + 1) * n;
    double* as = as_.data() + t * m;
    const double* asn = as_.data() + (t + 1) * m;
    double* ar = arho_.data() + t * N1;
    // x(t+1) = A x(t) + b m(t);  m = −k_mᵀx + u_a + θᵀx + ξ
    double am = 0;
    for (Eigen::Index i = 0; i < n; ++i) am += D.b(i) * axn[i];
    for (Eigen::Index j = 0; j < n; ++j) {
      double a = 0;
      for (Eigen::Index i = 0; i < n; ++i) a += A(i, j) * axn[i];
      ax[j] += a + am * (z[j] - D.k_m(j));
      grad[j] += am * x[j];
    }
    grad[i_xi] += am;
    aua_[t] += am;
    // s(t+1) = A_c s(t) + b_c v(t);  u_a(t) = c_cᵀ s(t) + d_c v(t)
    double av = C.dc() * aua_[t];
    for (Eigen::Index i = 0; i < m; ++i) av += C.bc()(i) * asn[i];
    for (Eigen::Index j = 0; j < m; ++j) {
      double a = 0;
      for (Eigen::Index i = 0; i < m; ++i) a += C.Ac()(i, j) * asn[i];
      as[j] += a + C.cc()(j) * aua_[t];
    }
    // v = k_g r − η̂,  η̂ = ρ̂ᵀ[x; 1]
    grad[i_r(t)] += D.k_g * av;
    const double aeta = -av;
    for (Eigen::Index i = 0; i < n; ++i) {
      ar[i] += aeta * x[i];
      ax[i] += aeta * rho[i];
    }
    ar[n] += aeta;
    if (t == 0) break;  // ρ̂(0) is a constant
    // (M5): ρ̂_i(t) = Π(ρ̂_i(t−1) + φ_i g),  g = e / q,  q = 1 + |x(t−1)|²,
    //       e = b0ᵀ(x(t) − A_m x(t−1) − b u_a(t−1)) − ρ̂(t−1)ᵀ[x(t−1); 1]
    const double* xp = X + (t - 1) * n;
    const double* rp = R + (t - 1) * N1;
    double* axp = ax_.data() + (t - 1) * n;
    double* arp = arho_.data() + (t - 1) * N1;
    const double g = hg_[t], q = hq_[t];
    double ag = 0;
    for (Eigen::Index i = 0; i <= n; ++i) {
      if (!hpass_[t * N1 + i]) continue;
      const double a = ar[i];
      arp[i] += a;
      if (i < n) {
        axp[i] += a * g;
        ag += a * xp[i];
      } else {
        ag += a;
      }
    }
    const double ae = ag / q, aq = -ag * g / q;
    for (Eigen::Index i = 0; i < n; ++i) axp[i] += 2 * aq * xp[i];
    for (Eigen::Index i = 0; i < n; ++i) ax[i] += ae * (D.b(i) / bb);
    for (Eigen::Index j = 0; j < n; ++j) {
      double a = 0;
      for (Eigen::Index i = 0; i < n; ++i) a += Am(i, j) * (D.b(i) / bb);
      axp[j] -= ae * a + ae * rp[j];
      arp[j] -= ae * xp[j];
    }
    arp[n] -= ae;
    double bb0 = 0;
    for (Eigen::Index i = 0; i < n; ++i) bb0 += (D.b(i) / bb) * D.b(i);
    aua_[t - 1] -= ae * bb0;
  }
  for (Eigen::Index j = 0; j < n; ++j) grad[n + 1 + j] += ax_[j];
  return f;
}

double LoopGradient::evaluate_forward(const double* z, int component, double sign, double* grad) {
  const Eigen::Index n = n_, m = m_, d = dim_;
  const adaptive::L1Design& D = setup_.design;
  const adaptive::Filter& C = D.filter;
  const Eigen::MatrixXd& A = setup_.A;
  const Eigen::MatrixXd& Am = D.A_m;
  const bool want = grad != nullptr;
  const double bb = D.b.squaredNorm();
  // Index helpers of the layout [θ | ξ | x0 | r(0..k)].
  const Eigen::Index i_xi = n;
  auto i_x0 = [n](Eigen::Index j) { return n + 1 + j; };
  auto i_r = [n](int t) { return 2 * n + 1 + t; };
  auto row = [d](std::vector<double>& v, Eigen::Index i) { return v.data() + i * d; };

  for (Eigen::Index i = 0; i < n; ++i) x_[i] = z[i_x0(i)];
  for (Eigen::Index i = 0; i <= n; ++i) rho_[i] = D.rho_hat0(i);
  std::fill(s_.begin(), s_.end(), 0.0);
  double ua_prev = 0;
  if (want) {
    std::fill(Dx_.begin(), Dx_.end(), 0.0);
    for (Eigen::Index i = 0; i < n; ++i) row(Dx_, i)[i_x0(i)] = 1.0;
    std::fill(Drho_.begin(), Drho_.end(), 0.0);
    std::fill(Ds_.begin(), Ds_.end(), 0.0);
    std::fill(Duap_.begin(), Duap_.end(), 0.0);
  }
  auto fail = [&]() {
    if (want) std::fill(grad, grad + d, 0.0);
    return -std::numeric_limits<double>::infinity();
  };

  for (int t = 0; t <= k_; ++t) {
    const double r = z[i_r(t)];
    if (t > 0) {
      // (M5) from x(t−1) = xp, u_a(t−1), x(t) = x: d = x − A_m xp − b u_a; e = b0ᵀd − ρ̂ᵀ[xp; 1];
      // g = e / (1 + xpᵀxp); ρ̂_i ← clip(ρ̂_i + φ_i g).
      double e = 0, eta_prev = 0, q = 1;
      for (Eigen::Index i = 0; i < n; ++i) {
        double amx = 0;
        for (Eigen::Index j = 0; j < n; ++j) amx += Am(i, j) * xp_[j];
        const double di = x_[i] - amx - D.b(i) * ua_prev;
        e += (D.b(i) / bb) * di;
        eta_prev += rho_[i] * xp_[i];
        q += xp_[i] * xp_[i];
      }
      eta_prev += rho_[n];
      e -= eta_prev;
      const double g = e / q;
      if (want) {
        // Dg = (De − g Dq) / q with De = b0ᵀDd − Dη̂(t−1), Dq = 2 xpᵀDxp.
        for (Eigen::Index c = 0; c < d; ++c) {
          double de = 0, dq = 0;
          for (Eigen::Index i = 0; i < n; ++i) {
            double amdx = 0;
            for (Eigen::Index j = 0; j < n; ++j) amdx += Am(i, j) * Dxp_[j * d + c];
            const double ddi = Dx_[i * d + c] - amdx - D.b(i) * Duap_[c];
            de += (D.b(i) / bb) * ddi - (Drho_[i * d + c] * xp_[i] + rho_[i] * Dxp_[i * d + c]);
            dq += 2 * xp_[i] * Dxp_[i * d + c];
          }
          de -= Drho_[n * d + c];
          Dg_[c] = (de - g * dq) / q;
        }
      }
      for (Eigen::Index i = 0; i <= n; ++i) {
        const double phi = i < n ? xp_[i] : 1.0;
        const double pre = rho_[i] + phi * g;
        const double lo = D.rho_lo(i), hi = D.rho_hi(i);
        const bool clipped = !(pre >= lo && pre <= hi) || lo == hi;
        rho_[i] = std::clamp(pre, lo, hi);
        if (want) {
          double* Dr = row(Drho_, i);
          if (clipped) {
            std::fill(Dr, Dr + d, 0.0);
          } else {
            const double* Dphi = i < n ? Dxp_.data() + i * d : nullptr;
            for (Eigen::Index c = 0; c < d; ++c) Dr[c] += (Dphi ? Dphi[c] * g : 0.0) + phi * Dg_[c];
          }
        }
      }
    }
    // (M6): η̂ = θ̂ᵀx + ξ̂, v = k_g r − η̂, u_a = c_cᵀs + d_c v, s ← A_c s + b_c v.
    double eta = 0;
    for (Eigen::Index i = 0; i < n; ++i) eta += rho_[i] * x_[i];
    eta += rho_[n];
    const double v = D.k_g * r - eta;
    double cs = 0;
    for (Eigen::Index i = 0; i < m; ++i) cs += C.cc()(i) * s_[i];
    const double ua = cs + C.dc() * v;
    if (want) {
      for (Eigen::Index c = 0; c < d; ++c) {
        double de = Drho_[n * d + c];
        for (Eigen::Index i = 0; i < n; ++i) de += Drho_[i * d + c] * x_[i] + rho_[i] * Dx_[i * d + c];
        Dv_[c] = -de;
      }
      Dv_[i_r(t)] += D.k_g;
      for (Eigen::Index c = 0; c < d; ++c) {
        double dcs = 0;
        for (Eigen::Index i = 0; i < m; ++i) dcs += C.cc()(i) * Ds_[i * d + c];
        Dua_[c] = dcs + C.dc() * Dv_[c];
      }
    }
    if (t == k_ && component == n) {
      const double eu = ua - D.k_g * r;
      if (!std::isfinite(eu)) return fail();
      if (want) {
        for (Eigen::Index c = 0; c < d; ++c) grad[c] = sign * Dua_[c];
        grad[i_r(t)] -= sign * D.k_g;
      }
      return sign * eu;
    }
    for (Eigen::Index i = 0; i < m; ++i) {
      double a = 0;
      for (Eigen::Index j = 0; j < m; ++j) a += C.Ac()(i, j) * s_[j];
      sn_[i] = a + C.bc()(i) * v;
    }
    if (want) {
      for (Eigen::Index i = 0; i < m; ++i)
        for (Eigen::Index c = 0; c < d; ++c) {
          double a = 0;
          for (Eigen::Index j = 0; j < m; ++j) a += C.Ac()(i, j) * Ds_[j * d + c];
          Dsn_[i * d + c] = a + C.bc()(i) * Dv_[c];
        }
      std::swap(Ds_, Dsn_);
    }
    std::swap(s_, sn_);
    // (M3), (M1): u = −k_mᵀx + u_a; m = u + θᵀx + ξ; x⁺ = A x + b m.
    double kx = 0, tx = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      kx += D.k_m(i) * x_[i];
      tx += z[i] * x_[i];
    }
    const double u = -kx + ua;
    const double mm = u + tx + z[i_xi];
    for (Eigen::Index i = 0; i < n; ++i) {
      double ax = 0;
      for (Eigen::Index j = 0; j < n; ++j) ax += A(i, j) * x_[j];
      xn_[i] = ax + D.b(i) * mm;
    }
    if (want) {
      for (Eigen::Index c = 0; c < d; ++c) {
        double dm = Dua_[c];
        for (Eigen::Index i = 0; i < n; ++i) dm += (z[i] - D.k_m(i)) * Dx_[i * d + c];
        Dm_[c] = dm;
      }
      for (Eigen::Index i = 0; i < n; ++i) Dm_[i] += x_[i];
      Dm_[i_xi] += 1.0;
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index c = 0; c < d; ++c) {
          double a = 0;
          for (Eigen::Index j = 0; j < n; ++j) a += A(i, j) * Dx_[j * d + c];
          Dxn_[i * d + c] = a + D.b(i) * Dm_[c];
        }
    }
    if (t == k_) {
      // (M21b): w(k) = x(k+1) − (A_m x(k) + b_ℓ1 r(k)).
      const Eigen::Index i = component;
      double ideal = 0;
      for (Eigen::Index j = 0; j < n; ++j) ideal += Am(i, j) * x_[j];
      ideal += D.b_l1(i) * r;
      const double w = xn_[i] - ideal;
      if (!std::isfinite(w)) return fail();
      if (want) {
        for (Eigen::Index c = 0; c < d; ++c) {
          double a = 0;
          for (Eigen::Index j = 0; j < n; ++j) a += Am(i, j) * Dx_[j * d + c];
          grad[c] = sign * (Dxn_[i * d + c] - a);
        }
        grad[i_r(t)] -= sign * D.b_l1(i);
      }
      return sign * w;
    }
    for (Eigen::Index i = 0; i < n; ++i)
      if (!std::isfinite(xn_[i])) return fail();
    std::swap(xp_, x_);
    std::swap(x_, xn_);
    ua_prev = ua;
    if (want) {
      std::swap(Dxp_, Dx_);
      std::swap(Dx_, Dxn_);
      std::swap(Duap_, Dua_);
    }
  }
  return fail();  // not reached: the loop returns at t = k
}

// ---- projected L-BFGS --------------------------------------------------------------------------

LbfgsResult maximize_projected_lbfgs(const ValueGradient& fun, const Projection& project,
                                     const std::vector<double>& lo, const std::vector<double>& hi,
                                     std::vector<double> z0, const LbfgsOptions& opt,
                                     const std::function<void()>& stop) {
  const std::size_t d = lo.size();
  if (hi.size() != d || z0.size() != d) throw std::invalid_argument("maximize_projected_lbfgs: size mismatch");
  std::vector<double> width(d);
  for (std::size_t j = 0; j < d; ++j) width[j] = std::max(0.0, hi[j] - lo[j]);
  // Work in u = (z − lo)/width; minimise F = −f.
  auto to_z = [&](const std::vector<double>& u) {
    std::vector<double> z(d);
    for (std::size_t j = 0; j < d; ++j) z[j] = width[j] > 0 ? std::clamp(lo[j] + width[j] * u[j], lo[j], hi[j]) : lo[j];
    return project(std::move(z));
  };
  auto to_u = [&](const std::vector<double>& z) {
    std::vector<double> u(d, 0.0);
    for (std::size_t j = 0; j < d; ++j) u[j] = width[j] > 0 ? (z[j] - lo[j]) / width[j] : 0.0;
    return u;
  };
  std::vector<double> gz(d), G(d);
  auto eval = [&](const std::vector<double>& z, std::vector<double>& Gu) {
    const double f = fun(z, &gz);
    for (std::size_t j = 0; j < d; ++j) Gu[j] = width[j] > 0 ? -gz[j] * width[j] : 0.0;
    return -f;
  };

  LbfgsResult res;
  std::vector<double> z = project(std::move(z0));
  std::vector<double> u = to_u(z);
  double F = eval(z, G);
  res.z = z;
  res.f = -F;
  if (!std::isfinite(F)) return res;

  std::deque<std::vector<double>> S, Y;
  std::deque<double> rho;
  std::vector<double> dir(d), alpha_buf;
  std::vector<char> free_var(d);
  int small_steps = 0;
  for (int it = 0; it < opt.max_iterations; ++it) {
    if (stop) stop();
    res.iterations = it + 1;
    // Free variables and the projected gradient (in u).
    double pg = 0;
    for (std::size_t j = 0; j < d; ++j) {
      const bool at_lo = u[j] <= 0 && G[j] > 0, at_hi = u[j] >= 1 && G[j] < 0;
      free_var[j] = width[j] > 0 && !at_lo && !at_hi;
      if (free_var[j]) pg = std::max(pg, std::abs(std::clamp(u[j] - G[j], 0.0, 1.0) - u[j]));
    }
    if (pg <= opt.tolerance * std::max(1.0, std::abs(F))) {
      res.converged = true;
      break;
    }
    // L-BFGS two-loop recursion on the free variables.
    auto dot_free = [&](const std::vector<double>& a, const std::vector<double>& b) {
      double s = 0;
      for (std::size_t j = 0; j < d; ++j)
        if (free_var[j]) s += a[j] * b[j];
      return s;
    };
    auto steepest = [&]() {
      double gmax = 0;
      for (std::size_t j = 0; j < d; ++j)
        if (free_var[j]) gmax = std::max(gmax, std::abs(G[j]));
      for (std::size_t j = 0; j < d; ++j) dir[j] = free_var[j] && gmax > 0 ? -0.25 * G[j] / gmax : 0.0;
    };
    bool used_memory = false;
    if (!S.empty()) {
      std::vector<double> q(d);
      for (std::size_t j = 0; j < d; ++j) q[j] = free_var[j] ? -G[j] : 0.0;
      alpha_buf.assign(S.size(), 0.0);
      bool ok = true;
      for (std::size_t p = S.size(); p-- > 0;) {
        const double sy = dot_free(S[p], Y[p]);
        if (!(sy > 0)) {
          ok = false;
          break;
        }
        alpha_buf[p] = dot_free(S[p], q) / sy;
        for (std::size_t j = 0; j < d; ++j)
          if (free_var[j]) q[j] -= alpha_buf[p] * Y[p][j];
      }
      if (ok) {
        const double sy = dot_free(S.back(), Y.back()), yy = dot_free(Y.back(), Y.back());
        const double gamma = yy > 0 ? sy / yy : 1.0;
        for (std::size_t j = 0; j < d; ++j) q[j] *= gamma;
        for (std::size_t p = 0; p < S.size(); ++p) {
          const double beta = dot_free(Y[p], q) / dot_free(S[p], Y[p]);
          for (std::size_t j = 0; j < d; ++j)
            if (free_var[j]) q[j] += (alpha_buf[p] - beta) * S[p][j];
        }
        dir = q;
        used_memory = dot_free(dir, G) < 0;
      }
    }
    if (!used_memory) steepest();

    // Projected backtracking along z(α) = P(z + α d), Armijo on the actual displacement.
    bool accepted = false;
    std::vector<double> u_new, z_new, G_new(d);
    double F_new = F;
    for (int attempt = 0; attempt < 2 && !accepted; ++attempt) {
      if (attempt == 1) {
        if (!used_memory) break;
        S.clear(), Y.clear(), rho.clear();
        steepest();
      }
      double a = 1.0;
      for (int bt = 0; bt < opt.max_backtracks; ++bt, a *= 0.5) {
        std::vector<double> ut(d);
        for (std::size_t j = 0; j < d; ++j) ut[j] = width[j] > 0 ? std::clamp(u[j] + a * dir[j], 0.0, 1.0) : 0.0;
        std::vector<double> zt = to_z(ut);
        ut = to_u(zt);
        double dec = 0;
        bool moved = false;
        for (std::size_t j = 0; j < d; ++j) {
          dec += G[j] * (ut[j] - u[j]);
          if (zt[j] != z[j]) moved = true;
        }
        if (!moved) break;  // the arc has collapsed onto z
        const double Ft = eval(zt, G_new);
        if (std::isfinite(Ft) && Ft <= F + 1e-4 * std::min(dec, 0.0) && Ft < F) {
          u_new = std::move(ut);
          z_new = std::move(zt);
          F_new = Ft;
          accepted = true;
          break;
        }
      }
    }
    if (!accepted) break;  // no ascent step along the gradient either: stalled (a kink or rounding)
    std::vector<double> s(d), y(d);
    double ss = 0, yy = 0, sy = 0;
    for (std::size_t j = 0; j < d; ++j) {
      s[j] = u_new[j] - u[j];
      y[j] = G_new[j] - G[j];
      ss += s[j] * s[j], yy += y[j] * y[j], sy += s[j] * y[j];
    }
    if (sy > 1e-10 * std::sqrt(ss * yy)) {
      S.push_back(std::move(s)), Y.push_back(std::move(y)), rho.push_back(1.0 / sy);
      if (static_cast<int>(S.size()) > opt.memory) S.pop_front(), Y.pop_front(), rho.pop_front();
    }
    const double gain = F - F_new;
    u = std::move(u_new);
    z = std::move(z_new);
    G = G_new;
    F = F_new;
    res.z = z;
    res.f = -F;
    small_steps = gain <= opt.f_tolerance * std::max(1.0, std::abs(F)) ? small_steps + 1 : 0;
    if (small_steps >= 2) {
      res.converged = true;
      break;
    }
  }
  return res;
}

}  // namespace tubecert::eval::detail
