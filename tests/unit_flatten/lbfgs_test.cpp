// SPDX-License-Identifier: GPL-3.0-or-later
// The L-BFGS core on textbook functions, independent of flattening.
#include "lbfgs.hpp"

#include <doctest/doctest.h>

using dihedra::flatten::detail::LbfgsSettings;
using dihedra::flatten::detail::minimize_lbfgs;
using dihedra::flatten::detail::SmoothFunction;

namespace {

/// Extended Rosenbrock: sum 100 (x_{2i+1} - x_{2i}^2)^2 + (1 - x_{2i})^2, minimum at 1.
class Rosenbrock final : public SmoothFunction {
public:
  double value(const Eigen::VectorXd& x) override {
    x_ = x;
    double f = 0;
    for (Eigen::Index i = 0; i + 1 < x.size(); i += 2)
      f += 100 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1 - x[i], 2);
    return f;
  }
  void gradient(Eigen::VectorXd& g) override {
    g.setZero(x_.size());
    for (Eigen::Index i = 0; i + 1 < x_.size(); i += 2) {
      const double r = x_[i + 1] - x_[i] * x_[i];
      g[i] = -400 * r * x_[i] - 2 * (1 - x_[i]);
      g[i + 1] = 200 * r;
    }
  }
private:
  Eigen::VectorXd x_;
};

/// 0.5 sum d_i (x_i - 1)^2 with d_i spread over six decades; optionally exposes its diagonal.
class Quadratic final : public SmoothFunction {
public:
  Quadratic(int n, bool expose) : d_(n), expose_(expose) {
    for (int i = 0; i < n; ++i) d_[i] = std::pow(10.0, 6.0 * i / (n - 1));
  }
  double value(const Eigen::VectorXd& x) override {
    x_ = x;
    return 0.5 * (d_.array() * (x.array() - 1).square()).sum();
  }
  void gradient(Eigen::VectorXd& g) override { g = d_.array() * (x_.array() - 1); }
  bool hessian_diagonal(Eigen::VectorXd& D) override {
    D = d_;
    return expose_;
  }
private:
  Eigen::VectorXd d_, x_;
  bool expose_;
};

} // namespace

TEST_CASE("lbfgs: extended Rosenbrock reaches its minimum") {
  Rosenbrock f;
  Eigen::VectorXd x(100);
  for (Eigen::Index i = 0; i < x.size(); i += 2) { x[i] = -1.2; x[i + 1] = 1; }
  LbfgsSettings s;
  s.max_iterations = 1000;
  s.gradient_tolerance = 1e-10;
  const auto out = minimize_lbfgs(f, x, s, {});
  CHECK((x.array() - 1).abs().maxCoeff() < 1e-6);
  CHECK(out.value < 1e-12);
  CHECK(out.iterations < 1000);
}

TEST_CASE("lbfgs: a diagonal preconditioner solves an ill conditioned quadratic at once") {
  const int n = 50;
  LbfgsSettings s;
  s.max_iterations = 500;
  s.gradient_tolerance = 1e-8;
  Quadratic plain(n, false), scaled(n, true);
  Eigen::VectorXd x1 = Eigen::VectorXd::Zero(n), x2 = x1;
  const auto a = minimize_lbfgs(plain, x1, s, {});
  const auto b = minimize_lbfgs(scaled, x2, s, {});
  CHECK((x2.array() - 1).abs().maxCoeff() < 1e-8);
  CHECK(b.iterations <= 2);
  CHECK(a.iterations > 10 * b.iterations);
}

TEST_CASE("lbfgs: the monitor stops the run") {
  Rosenbrock f;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(4, -1.0);
  int calls = 0;
  const auto out = minimize_lbfgs(f, x, {}, [&](int it, const Eigen::VectorXd&, double) {
    ++calls;
    return it == 3;
  });
  CHECK(out.stopped);
  CHECK(out.iterations == 3);
  CHECK(calls == 3);
}

TEST_CASE("lbfgs: a point outside the domain makes the line search back off") {
  // f = x - log(x) is +inf for x <= 0; from x = 5 the first full step overshoots below 0.
  class Barrier final : public SmoothFunction {
  public:
    double value(const Eigen::VectorXd& x) override {
      x_ = x[0];
      return x_ > 0 ? x_ - std::log(x_) : std::numeric_limits<double>::infinity();
    }
    void gradient(Eigen::VectorXd& g) override { g = Eigen::VectorXd::Constant(1, 1 - 1 / x_); }
  private:
    double x_ = 0;
  } f;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 5.0);
  LbfgsSettings s;
  s.gradient_tolerance = 1e-10;
  minimize_lbfgs(f, x, s, {});
  CHECK(x[0] == doctest::Approx(1.0).epsilon(1e-8));
}
