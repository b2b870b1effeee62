// SPDX-License-Identifier: GPL-3.0-or-later
#include "lbfgs.hpp"

#include <cmath>
#include <deque>
#include <limits>

namespace dihedra::flatten::detail {

namespace {

/// One trial of a line search: step a, value f, directional derivative g (NaN if unknown).
struct Trial {
  double a = 0, f = 0, g = std::numeric_limits<double>::quiet_NaN();
  bool has_g() const { return !std::isnan(g); }
};

/// Minimizer of the cubic (or, without the derivative at hi, the quadratic) through the two
/// trials, safeguarded to stay well inside the bracket (Nocedal & Wright, Sec. 3.5).
double interpolate(const Trial& lo, const Trial& hi) {
  const double left = std::min(lo.a, hi.a), right = std::max(lo.a, hi.a), width = right - left;
  double a = std::numeric_limits<double>::quiet_NaN();
  if (std::isfinite(hi.f)) {
    if (hi.has_g()) {
      const double d1 = lo.g + hi.g - 3 * (lo.f - hi.f) / (lo.a - hi.a);
      const double disc = d1 * d1 - lo.g * hi.g;
      if (disc >= 0) {
        const double d2 = std::copysign(std::sqrt(disc), hi.a - lo.a);
        a = hi.a - (hi.a - lo.a) * (hi.g + d2 - d1) / (hi.g - lo.g + 2 * d2);
      }
    } else {
      const double da = hi.a - lo.a;
      const double curvature = hi.f - lo.f - lo.g * da;
      if (curvature > 0) a = lo.a - lo.g * da * da / (2 * curvature);
    }
  }
  if (!std::isfinite(a) || a < left + 0.1 * width || a > right - 0.1 * width) a = 0.5 * (left + right);
  return a;
}

struct SearchResult {
  bool ok = false;
  double a = 0, f = 0;
  int evaluations = 0;
};

/// Strong Wolfe line search from x along d. On success x_new / g_new hold the accepted point
/// and it is the point of the last value()/gradient() calls.
SearchResult strong_wolfe(SmoothFunction& fn, const Eigen::VectorXd& x, const Eigen::VectorXd& d, double f0,
                          double dg0, double a_init, const LbfgsSettings& s, Eigen::VectorXd& x_new,
                          Eigen::VectorXd& g_new) {
  SearchResult r;
  const auto evaluate = [&](double a, bool with_gradient_if_armijo, Trial& t, double f_ref) {
    t = Trial{a, 0};
    x_new = x + a * d;
    t.f = fn.value(x_new);
    ++r.evaluations;
    const bool armijo = std::isfinite(t.f) && t.f <= f0 + s.c1 * a * dg0 && t.f < f_ref;
    if (armijo && with_gradient_if_armijo) {
      fn.gradient(g_new);
      t.g = g_new.dot(d);
    }
    return armijo;
  };
  const auto zoom = [&](Trial lo, Trial hi) {
    // lo: best Armijo point so far, with its derivative; hi: the other end of the bracket.
    while (r.evaluations < s.max_evaluations_per_search) {
      const double a = interpolate(lo, hi);
      if (std::abs(hi.a - lo.a) <= 1e-16 * std::max(1.0, lo.a)) break;
      Trial t;
      if (!evaluate(a, true, t, lo.f)) { hi = t; continue; }
      if (std::abs(t.g) <= -s.c2 * dg0) { r.ok = true; r.a = t.a; r.f = t.f; return; }
      if (t.g * (hi.a - lo.a) >= 0) hi = lo;
      lo = t;
    }
    if (lo.a > 0) {  // sufficient decrease without the curvature condition: still a step
      evaluate(lo.a, true, lo, std::numeric_limits<double>::infinity());
      r.ok = true; r.a = lo.a; r.f = lo.f;
    }
  };

  Trial prev{0, f0, dg0};
  double a = a_init;
  for (int i = 1; r.evaluations < s.max_evaluations_per_search; ++i) {
    Trial t;
    const bool armijo = evaluate(a, true, t, i > 1 ? prev.f : std::numeric_limits<double>::infinity());
    if (!armijo) { zoom(prev, t); return r; }
    if (std::abs(t.g) <= -s.c2 * dg0) { r.ok = true; r.a = t.a; r.f = t.f; return r; }
    if (t.g >= 0) { zoom(t, prev); return r; }
    prev = t;
    a *= 4;
  }
  if (prev.a > 0) {
    Trial t;
    evaluate(prev.a, true, t, std::numeric_limits<double>::infinity());
    r.ok = true; r.a = t.a; r.f = t.f;
  }
  return r;
}

struct Pair { Eigen::VectorXd s, y; double rho; };

/// Two-loop recursion: returns -H g with H0 = gamma D^-1 (or gamma I).
void direction(const std::deque<Pair>& pairs, const Eigen::VectorXd& g, const Eigen::VectorXd* D,
               Eigen::VectorXd& d) {
  Eigen::VectorXd q = g;
  std::vector<double> alpha(pairs.size());
  for (int i = static_cast<int>(pairs.size()) - 1; i >= 0; --i) {
    alpha[i] = pairs[i].rho * pairs[i].s.dot(q);
    q -= alpha[i] * pairs[i].y;
  }
  if (D) q.array() /= D->array();
  if (!pairs.empty()) {
    const Pair& p = pairs.back();
    const double yHy = D ? (p.y.array().square() / D->array()).sum() : p.y.squaredNorm();
    q *= 1.0 / (p.rho * yHy);  // gamma = s.y / y.H0.y (Oren-Spedicato / Shanno-Phua scaling)
  }
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const double beta = pairs[i].rho * pairs[i].y.dot(q);
    q += (alpha[i] - beta) * pairs[i].s;
  }
  d = -q;
}

} // namespace

LbfgsOutcome minimize_lbfgs(SmoothFunction& fn, Eigen::VectorXd& x, const LbfgsSettings& s,
                            const std::function<bool(int, const Eigen::VectorXd&, double)>& monitor) {
  LbfgsOutcome out;
  Eigen::VectorXd g, D, d, x_new, g_new;
  double fx = fn.value(x);
  ++out.evaluations;
  fn.gradient(g);
  bool have_D = fn.hessian_diagonal(D);
  std::deque<Pair> pairs;
  int stall = 0;
  while (out.iterations < s.max_iterations) {
    if (s.gradient_tolerance > 0 && g.lpNorm<Eigen::Infinity>() <= s.gradient_tolerance) break;
    direction(pairs, g, have_D ? &D : nullptr, d);
    double dg0 = g.dot(d);
    if (!(dg0 < 0)) {  // lost descent (numerical): restart from the scaled gradient
      pairs.clear();
      direction(pairs, g, have_D ? &D : nullptr, d);
      dg0 = g.dot(d);
      if (!(dg0 < 0)) { out.stalled = true; break; }
    }
    const double a_init = (pairs.empty() && !have_D) ? 1.0 / std::max(g.norm(), 1e-300) : 1.0;
    const SearchResult ls = strong_wolfe(fn, x, d, fx, dg0, a_init, s, x_new, g_new);
    out.evaluations += ls.evaluations;
    if (!ls.ok) {
      if (pairs.empty()) { out.stalled = true; break; }
      pairs.clear();  // retry once along the (scaled) gradient
      fn.value(x);    // restore the function's state at x
      fn.gradient(g);
      continue;
    }
    Pair p{x_new - x, g_new - g, 0};
    const double sy = p.s.dot(p.y);
    if (sy > 1e-12 * p.s.norm() * p.y.norm()) {
      p.rho = 1.0 / sy;
      pairs.push_back(std::move(p));
      if (static_cast<int>(pairs.size()) > s.memory) pairs.pop_front();
    }
    const double decrease = fx - ls.f;
    x.swap(x_new);
    g.swap(g_new);
    fx = ls.f;
    have_D = fn.hessian_diagonal(D);
    ++out.iterations;
    if (monitor && monitor(out.iterations, x, fx)) { out.stopped = true; break; }
    stall = decrease <= s.stall_tolerance * std::abs(fx) ? stall + 1 : 0;
    if (stall >= s.stall_iterations) { out.stalled = true; break; }
  }
  out.value = fx;
  return out;
}

} // namespace dihedra::flatten::detail
