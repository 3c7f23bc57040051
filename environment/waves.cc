#include "flotilla/waves.h"

#include <cmath>
#include <stdexcept>

#include "flotilla/current.h"

namespace flotilla {

double Waves::Spectrum(const WaveSpec& w, double omega) {
  if (omega <= 0) return 0;
  const double wp = 2 * M_PI / w.Tp, sigma = omega <= wp ? 0.07 : 0.09;
  const double shape = std::exp(-(omega - wp) * (omega - wp) / (2 * sigma * sigma * wp * wp));
  return (1 - 0.287 * std::log(w.gamma)) * 5.0 / 16.0 * w.Hs * w.Hs * std::pow(wp, 4) * std::pow(omega, -5) *
         std::exp(-1.25 * std::pow(wp / omega, 4)) * std::pow(w.gamma, shape);
}

Waves::Waves(const WaveSpec& spec, uint64_t seed) : spec_(spec) {
  if (!(spec.Hs >= 0) || !(spec.Tp > 0) || !(spec.gamma >= 1) || spec.harmonics < 1) {
    throw std::invalid_argument("waves need Hs >= 0, Tp > 0, gamma >= 1 and at least one harmonic");
  }
  const double wp = 2 * M_PI / spec.Tp, low = 0.5 * wp, high = 3 * wp;
  const double step = (high - low) / spec.harmonics;
  NormalStream random(StreamSeed(seed, "waves"));
  double mean_square = 0;
  for (int k = 0; k < spec.harmonics; ++k) {
    // one frequency drawn in each band: no common period, so the record never repeats
    const double omega = low + (k + random.Uniform()) * step;
    const double amplitude = std::sqrt(2 * Spectrum(spec, omega) * step);
    harmonics_.push_back({amplitude, omega, omega * omega / kGravity, 2 * M_PI * random.Uniform()});
    mean_square += amplitude * amplitude / 2;
  }
  // exactly H_s^2 / 16 (the band and the sampling hold slightly less or more)
  const double scale = mean_square > 0 ? std::sqrt(spec.Hs * spec.Hs / 16 / mean_square) : 0;
  for (Harmonic& h : harmonics_) h.amplitude *= scale;
}

double Waves::Elevation(double x, double y, double t) const {
  const double xi = x * std::cos(spec_.direction) + y * std::sin(spec_.direction);
  double zeta = 0;
  for (const Harmonic& h : harmonics_) zeta += h.amplitude * std::cos(h.frequency * t - h.wavenumber * xi + h.phase);
  return zeta;
}

double Waves::Slope(double x, double y, double t) const {
  const double xi = x * std::cos(spec_.direction) + y * std::sin(spec_.direction);
  double slope = 0;
  for (const Harmonic& h : harmonics_) {
    slope += h.amplitude * h.wavenumber * std::sin(h.frequency * t - h.wavenumber * xi + h.phase);
  }
  return slope;
}

double Waves::AmplitudeSum() const {
  double sum = 0;
  for (const Harmonic& h : harmonics_) sum += h.amplitude;
  return sum;
}

double Waves::SlopeBound() const {
  double sum = 0;
  for (const Harmonic& h : harmonics_) sum += h.amplitude * h.wavenumber;
  return sum;
}

void WaveEffect::Add(int vessel, double t, const VesselState& state, double force[3]) const {
  const HullParameters& p = hulls_[static_cast<size_t>(vessel)];
  if (p.K_X == 0 && p.K_Y == 0 && p.K_N == 0) return;
  const double push = -waves_->Slope(state.x, state.y, t);  // per unit gain, along the direction of travel
  const double relative = waves_->spec().direction - state.psi;
  force[0] += p.K_X * std::cos(relative) * push;
  force[1] += p.K_Y * std::sin(relative) * push;
  force[2] += p.K_N * std::sin(2 * relative) * push;
}

}  // namespace flotilla
