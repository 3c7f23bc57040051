// Adaptive switching gains, the paper's second future direction: a law's γ becomes a state of
// each follower, γ̇_i = κ ‖σ_i‖₁ while ‖σ_i‖∞ > ε_a (else 0) − λ (γ_i − γ_0), from γ_i(0) = γ_0,
// where σ_i is the argument of the law's sgn. No disturbance bound is needed to choose γ; the
// dead zone ε_a keeps γ from creeping up on chattering, the leakage λ (σ-modification) pulls it
// back once the disturbance eases. The paper proves nothing for these laws: runs measure them.
#ifndef FLOTILLA_ADAPTIVE_H_
#define FLOTILLA_ADAPTIVE_H_

#include <memory>

#include "flotilla/controllers.h"
#include "flotilla/law_registry.h"

namespace flotilla {

struct Adaptation {
  double kappa = 1;    // adaptation rate (> 0)
  double eps_a = 0;    // dead zone on ‖σ‖∞ (>= 0; 0: none)
  double lambda = 0;   // leakage towards γ_0 (>= 0; 0: none)
  double gamma0 = 0;   // γ_i(0) (>= 0)
};

// Any SwitchingLaw with its γ made a state: the law's state, then γ_i (state_size() + 1).
class AdaptiveGainLaw final : public FollowerController {
 public:
  AdaptiveGainLaw(std::unique_ptr<SwitchingLaw> law, Adaptation adaptation);
  int state_size() const override { return law_->state_size() + 1; }
  bool needs_relative_velocity() const override { return law_->needs_relative_velocity(); }
  void InitialState(const FollowerStart& start, double* state) const override;
  ControlInput Compute(const FollowerObservation& obs, const double* state, double* state_derivative) const override;
  std::optional<double> SwitchingGain(const double* state) const override { return state[law_->state_size()]; }
  // d/dt γ for a given σ and γ (what Compute appends)
  double GainRate(const Vec2& sigma, double gamma) const;

 private:
  std::unique_ptr<SwitchingLaw> law_;
  Adaptation adaptation_;
};

// "velocity-adaptive" (k k_P k_I kappa eps_a lambda gamma0: law 1 with σ = its sliding variable)
// and "no-velocity-adaptive" (k1 k2 k3 kappa eps_a lambda gamma0: law 2 with σ = η − v_h).
LawDefinition VelocityAdaptiveDefinition();
LawDefinition NoVelocityAdaptiveDefinition();

}  // namespace flotilla

#endif  // FLOTILLA_ADAPTIVE_H_
