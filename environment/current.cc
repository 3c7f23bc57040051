#include "flotilla/current.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace flotilla {

uint64_t NormalStream::Next() {
  state_ += 0x9e3779b97f4a7c15ull;
  return SplitMix64(state_ - 0x9e3779b97f4a7c15ull);
}

double NormalStream::Uniform() {
  // 53 random bits, shifted off 0 so that the logarithm below is finite
  return (static_cast<double>(Next() >> 11) + 0.5) * 0x1.0p-53;
}

double NormalStream::Normal() {
  if (spare_) {
    const double x = *spare_;
    spare_.reset();
    return x;
  }
  const double radius = std::sqrt(-2.0 * std::log(Uniform())), angle = 2.0 * M_PI * Uniform();
  spare_ = radius * std::sin(angle);
  return radius * std::cos(angle);
}

uint64_t StreamSeed(uint64_t seed, const char* part, uint64_t index) {
  const uint64_t h = Fnv1a64(part);
  return SplitMix64(seed ^ SplitMix64(h ^ SplitMix64(index)));
}

Flow::Flow(const FlowSpec& spec, uint64_t seed, double duration, const char* stream)
    : spec_(spec), cos_(std::cos(spec.direction)), sin_(std::sin(spec.direction)) {
  if (!spec.variation) return;
  const FlowSpec::Variation& g = *spec.variation;
  if (!(g.interval > 0) || !(g.mu > 0)) throw std::invalid_argument("current variation needs interval > 0 and mu > 0");
  // exact discretisation of x' + mu x = w over one interval, stationary variance sigma^2
  const double decay = std::exp(-g.mu * g.interval);
  const double spread = g.sigma * std::sqrt(1 - decay * decay);
  const double needed = std::ceil(duration / g.interval) + 2;
  if (!(needed <= 1e7)) {
    throw std::invalid_argument(std::string(stream) + "'s variation over " + std::to_string(duration) + " s at an interval of " +
                                std::to_string(g.interval) + " s needs more than 1e7 knots: use a longer interval");
  }
  const size_t count = static_cast<size_t>(needed);
  NormalStream noise(StreamSeed(seed, stream));
  knots_.reserve(count);
  double x = g.sigma * noise.Normal();  // from the stationary distribution
  for (size_t k = 0; k < count; ++k) {
    // the bounds clip the speed; x stays what the speed shows, so that a clipped stretch ends
    x = std::clamp(spec.speed + x, g.v_min, g.v_max) - spec.speed;
    knots_.push_back(spec.speed + x);
    x = decay * x + spread * noise.Normal();
  }
  // tangents for a monotone C1 cubic between the knots (Fritsch and Butland): the water's
  // acceleration is then continuous, so that an RK4 stage a rounding error either side of a
  // knot sees the same force, and the speed stays within its neighbours' range, so within bounds
  slopes_.assign(knots_.size(), 0.0);
  for (size_t k = 1; k + 1 < knots_.size(); ++k) {
    const double before = (knots_[k] - knots_[k - 1]) / g.interval, after = (knots_[k + 1] - knots_[k]) / g.interval;
    if (before * after > 0) slopes_[k] = 2 * before * after / (before + after);
  }
}

// the cubic on interval k at fraction s in [0, 1): value and d/dt
void Flow::Interpolate(double t, double* speed, double* rate) const {
  const double interval = spec_.variation->interval;
  const double position = std::max(t, 0.0) / interval;
  const size_t k = static_cast<size_t>(position);
  if (k + 1 >= knots_.size()) {
    *speed = knots_.back();
    *rate = 0;
    return;
  }
  const double s = position - static_cast<double>(k), s2 = s * s, s3 = s2 * s;
  const double y0 = knots_[k], y1 = knots_[k + 1], m0 = slopes_[k] * interval, m1 = slopes_[k + 1] * interval;
  *speed = (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * m1;
  *rate = ((6 * s2 - 6 * s) * y0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * y1 + (3 * s2 - 2 * s) * m1) / interval;
}

double Flow::Speed(double t) const {
  if (knots_.empty()) return spec_.speed;
  double speed, rate;
  Interpolate(t, &speed, &rate);
  return speed;
}

FlowVelocity Flow::At(double t) const {
  if (knots_.empty()) return {spec_.speed * cos_, spec_.speed * sin_, 0, 0};
  double speed, rate;
  Interpolate(t, &speed, &rate);
  return {speed * cos_, speed * sin_, rate * cos_, rate * sin_};
}

}  // namespace flotilla
