// A flow: the ocean current, or the wind (the same kind of motion, of air). Uniform in space, in
// the world frame, irrotational. The hull's damping and Coriolis terms act on the velocity
// relative to the current (force_terms.h); the wind's force on the relative air (wind.h). Once
// made, a flow is a deterministic function of time: the same at every RK4 stage, on every engine
// and thread.
#ifndef FLOTILLA_CURRENT_H_
#define FLOTILLA_CURRENT_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "flotilla/hash.h"  // SplitMix64 (Steele, Lea, Flood 2014)

namespace flotilla {

// What a scene says of a flow (flotilla/current and flotilla/current_variation, or
// flotilla/wind and flotilla/wind_gusts).
struct FlowSpec {
  double speed = 0;      // mean speed V̄_c, m/s
  double direction = 0;  // rad, counter-clockwise from world x: the direction it flows towards
  // a first-order Gauss-Markov variation of the speed, V_c = V̄_c + x, x' + μ x = w, with x's
  // stationary standard deviation σ and V_c kept within [v_min, v_max]; sampled exactly at knots
  // `interval` s apart, joined by a monotone C1 cubic (so the water's acceleration is continuous)
  struct Variation {
    double mu = 0, sigma = 0, v_min = 0, v_max = 0, interval = 0;
  };
  std::optional<Variation> variation;
};

// A flow's world velocity and its time derivative at one time.
struct FlowVelocity {
  double vx = 0, vy = 0;  // m/s
  double ax = 0, ay = 0;  // m/s^2 (zero for a constant current)
};

class Flow {
 public:
  // the varying speed is generated from `seed` over [0, duration]; after it the last knot holds.
  // `stream` names the random stream (StreamSeed): the wind is a flow of the same kind
  Flow(const FlowSpec& spec, uint64_t seed, double duration, const char* stream = "current");
  FlowVelocity At(double t) const;
  double Speed(double t) const;  // V_c(t)
  const FlowSpec& spec() const { return spec_; }
  bool constant() const { return !spec_.variation; }
  const std::vector<double>& knots() const { return knots_; }  // V_c at k * interval

 private:
  void Interpolate(double t, double* speed, double* rate) const;
  FlowSpec spec_;
  double cos_ = 1, sin_ = 0;
  std::vector<double> knots_, slopes_;
};

// A reproducible stream of standard normal numbers: SplitMix64 and Box-Muller, written out so that
// the same seed gives the same numbers with any standard library.
class NormalStream {
 public:
  explicit NormalStream(uint64_t seed) : state_(seed) {}
  double Uniform();  // (0, 1)
  double Normal();

 private:
  uint64_t Next();
  uint64_t state_;
  std::optional<double> spare_;
};


// The seed of one random part of a run (e.g. "current"), from the run's seed.
uint64_t StreamSeed(uint64_t seed, const char* part, uint64_t index = 0);

}  // namespace flotilla

#endif  // FLOTILLA_CURRENT_H_
