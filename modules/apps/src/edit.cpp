// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/apps/edit.hpp>
#include <dihedra/core/errors.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace dihedra::apps {

namespace {
constexpr double kMargin = 1e-6;

// Reflect x into [lo, hi] (noise that pushes an angle past 0 or pi comes back inside).
double reflect_into(double x, double lo, double hi) {
  const double span = hi - lo;
  double y = std::fmod(x - lo, 2 * span);
  if (y < 0) y += 2 * span;
  return lo + (y <= span ? y : 2 * span - y);
}

// Standard normal samples by Box-Muller from 53-bit uniforms: portable and reproducible.
class Gaussian {
public:
  explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    if (has_spare_) { has_spare_ = false; return spare_; }
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;          // [0, 1)
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2 * std::numbers::pi * u2);
  }
private:
  std::mt19937_64 rng_;
  double spare_ = 0;
  bool has_spare_ = false;
};
} // namespace

void jitter(format::AngleField& field, double degrees, std::uint64_t seed) {
  if (!std::isfinite(degrees) || degrees < 0)
    throw InvalidInput("jitter: --degrees must be a finite number >= 0, got " + std::to_string(degrees));
  Gaussian normal(seed);
  const double sigma = degrees * std::numbers::pi / 180.0;
  for (Eigen::Index t = 0; t < field.angles.rows(); ++t)
    for (int c = 0; c < 6; ++c)
      field.angles(t, c) = reflect_into(field.angles(t, c) + sigma * normal(), kMargin, std::numbers::pi - kMargin);
}

double regular_angle() { return std::acos(1.0 / 3.0); }

void make_regular(format::AngleField& field) {
  field.angles.setConstant(regular_angle());
  field.positions.reset();
}

} // namespace dihedra::apps
