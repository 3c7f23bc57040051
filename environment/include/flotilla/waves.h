// A long-crested sea from a JONSWAP spectrum, as a sum of harmonics with seeded random phases and
// jittered frequencies (so the record does not repeat), and its first-order wave forces.
//   S(ω) = (1 - 0.287 ln γ) (5/16) H_s² ω_p⁴ ω⁻⁵ exp(-(5/4)(ω_p/ω)⁴) γ^exp(-(ω - ω_p)² / (2 σ² ω_p²)),
//   σ = 0.07 (ω <= ω_p) or 0.09, ω_p = 2π / T_p;   ζ(x, y, t) = Σ A_k cos(ω_k t - k_k ξ + ε_k),
// ξ = x cos β + y sin β, deep water k_k = ω_k² / g, A_k = sqrt(2 S(ω_k) Δω), normalised so that the
// mean square Σ A_k² / 2 is exactly H_s² / 16.
// Forces (a simplification, no RAO data assumed): the Froude-Krylov force of a hull small against
// the wavelength, the displaced water's mass times the surface water's acceleration -g ∂ζ/∂ξ, along
// β, through per-axis gains of the vessel type (HullParameters::K_X, K_Y in N per unit slope,
// ρ g ∇ for that estimate; K_N in N m per unit slope):
//   τ_wave = -∂ζ/∂ξ (x, y, t) [K_X cos(β - ψ), K_Y sin(β - ψ), K_N sin 2(β - ψ)].
#ifndef FLOTILLA_WAVES_H_
#define FLOTILLA_WAVES_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "flotilla/environment.h"

namespace flotilla {

inline constexpr double kGravity = 9.81;  // m/s^2

struct WaveSpec {
  double Hs = 0;         // significant wave height, m
  double Tp = 0;         // peak period, s
  double gamma = 3.3;    // JONSWAP peak enhancement (1: Pierson-Moskowitz)
  double direction = 0;  // rad, counter-clockwise from world x: where the waves travel
  int harmonics = 100;   // over [0.5, 3] ω_p
};

class Waves {
 public:
  struct Harmonic {
    double amplitude, frequency, wavenumber, phase;  // m, rad/s, rad/m, rad
  };
  Waves(const WaveSpec& spec, uint64_t seed);
  static double Spectrum(const WaveSpec& spec, double omega);  // S(ω), m² s
  double Elevation(double x, double y, double t) const;       // ζ, m
  double Slope(double x, double y, double t) const;           // ∂ζ/∂ξ along the direction of travel
  const WaveSpec& spec() const { return spec_; }
  const std::vector<Harmonic>& harmonics() const { return harmonics_; }
  double AmplitudeSum() const;  // Σ A_k: a bound of |ζ|
  double SlopeBound() const;    // Σ k_k A_k: a bound of |∂ζ/∂ξ|

 private:
  WaveSpec spec_;
  std::vector<Harmonic> harmonics_;
};

class WaveEffect final : public EnvironmentEffect {
 public:
  WaveEffect(std::shared_ptr<const Waves> waves, std::vector<HullParameters> hulls)
      : waves_(std::move(waves)), hulls_(std::move(hulls)) {}
  const char* name() const override { return "waves"; }
  void Add(int vessel, double t, const VesselState& state, double force[3]) const override;

 private:
  std::shared_ptr<const Waves> waves_;
  std::vector<HullParameters> hulls_;
};

}  // namespace flotilla

#endif  // FLOTILLA_WAVES_H_
