// The decay model of identify_free_decay in its scaled form (steps.hpp): normal equations, Cholesky
// factor, covariance, evaluation and the change of time origin.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "identify/steps.hpp"

namespace scanbound::detail::identify {

Normal accumulate(const Data& d, std::size_t i0, std::size_t i1, double T, const Vec6& x) {
  const double a = x[0], b = x[1];
  double N[6][6] = {};
  double g[6] = {};
  double ff = 0, m = 0;
  sweep_model(d, i0, i1, T, x, [&](std::size_t i, double tau, double ec, double es, double osc, double model) {
    const double wi = d.w[i];
    if (wi == 0) return;
    const double f = model - d.y[i];
    const double J[6] = {ec, es, -tau * osc, tau * (b * ec - a * es), 1.0, tau};
    for (int r = 0; r < 6; ++r) {
      const double jr = wi * J[r];
      g[r] += jr * f;
      for (int c = r; c < 6; ++c) N[r][c] += jr * J[c];
    }
    ff += wi * f * f;
    m += wi;
  });
  Normal out;
  for (int r = 0; r < 6; ++r) {
    out.g[r] = g[r];
    for (int c = r; c < 6; ++c) out.N(r, c) = out.N(c, r) = N[r][c];
  }
  out.ff = ff;
  out.m = m;
  return out;
}

bool cholesky_upper(const Mat6& N, Mat6& R, Vec6& dscale) {
  for (int j = 0; j < 6; ++j) dscale[j] = N(j, j) > 0 && std::isfinite(N(j, j)) ? std::sqrt(N(j, j)) : 1.0;
  Mat6 Ns = dscale.asDiagonal().inverse() * N * dscale.asDiagonal().inverse();
  for (double ridge : {0.0, 1e-14, 1e-12, 1e-10, 1e-8}) {
    Eigen::LLT<Mat6> llt(Ns + ridge * Mat6::Identity());
    if (llt.info() == Eigen::Success) {
      const Mat6 U = llt.matrixU();
      R = U * dscale.asDiagonal();  // N = D L L^T D = (L^T D)^T (L^T D)
      return R.allFinite();
    }
  }
  return false;
}

// C = s^2 N^{-1} = s^2 R^{-1} R^{-T} with R^T R = N.
Mat6 covariance(const Mat6& N, double s2, const Mat6& fallback) {
  Mat6 R;
  Vec6 ds;
  if (!cholesky_upper(N, R, ds)) return fallback;
  const Mat6 Rinv = R.triangularView<Eigen::Upper>().solve(Mat6::Identity());
  return s2 * Rinv * Rinv.transpose();
}

Vec6 to_x(const Params& p, double T) { return (Vec6() << p.a, p.b, p.sigma * T, p.omega * T, p.c0, p.c1 * T).finished(); }

Params from_x(const Vec6& x, double T) {
  Params p{x[0], x[1], x[2] / T, x[3] / T, x[4], x[5] / T};
  if (p.omega < 0) {  // cos is even: (omega, b) and (-omega, -b) are the same model
    p.omega = -p.omega;
    p.b = -p.b;
  }
  return p;
}

// With u = tau - delta the model is y = e^{-sigma u} (a' cos omega u + b' sin omega u) + c0' + c1 u,
//   a' = e^{-sigma delta} (a cos omega delta + b sin omega delta),
//   b' = e^{-sigma delta} (b cos omega delta - a sin omega delta),  c0' = c0 + c1 delta.
Params shift_origin(const Params& p, double delta) {
  const double e = std::exp(-p.sigma * delta), c = std::cos(p.omega * delta), s = std::sin(p.omega * delta);
  Params q = p;
  q.a = e * (p.a * c + p.b * s);
  q.b = e * (p.b * c - p.a * s);
  q.c0 = p.c0 + p.c1 * delta;
  return q;
}

double eval_model(const Params& p, double tau_s) {
  return std::exp(-p.sigma * tau_s) * (p.a * std::cos(p.omega * tau_s) + p.b * std::sin(p.omega * tau_s)) + p.c0 +
         p.c1 * tau_s;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace scanbound::detail::identify
