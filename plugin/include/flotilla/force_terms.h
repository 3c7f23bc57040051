// The plant's named force terms. A vessel obeys M nu' = tau + f, f = environment + sum of terms;
// MuJoCo integrates the rigid body and, through the mass matrix the plugin writes, the added
// mass; every velocity-dependent hull force is a term. A new term is one ForceTerm class in a
// file of its own and one RegisterForceTerm; a scene's vessels get the default terms.
#ifndef FLOTILLA_FORCE_TERMS_H_
#define FLOTILLA_FORCE_TERMS_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "flotilla/vessel_parameters.h"

namespace flotilla {

// One vessel's body-frame velocity nu = [u, v, r].
struct BodyVelocity {
  double u = 0, v = 0, r = 0;
};

class ForceTerm {
 public:
  virtual ~ForceTerm() = default;
  virtual const char* name() const = 0;
  // adds the term's body-frame force [X, Y, N] on a vessel of this hull moving at nu
  virtual void Add(const HullParameters& hull, const BodyVelocity& nu, double force[3]) const = 0;
};

// -D_L nu, the linear damping with its d23 and d32 couplings.
class LinearDamping final : public ForceTerm {
 public:
  const char* name() const override { return "damping"; }
  void Add(const HullParameters& hull, const BodyVelocity& nu, double force[3]) const override;
};

// -D_NL(nu) nu, the quadratic and cubic damping (HullParameters); nothing for a linear hull.
class NonlinearDamping final : public ForceTerm {
 public:
  const char* name() const override { return "nonlinear_damping"; }
  void Add(const HullParameters& hull, const BodyVelocity& nu, double force[3]) const override;
};

// What MuJoCo's rigid-body dynamics lack of -C(nu) nu for the total inertia M in the body frame:
// -C(nu) nu - M sigma with sigma = [r v, -r u, 0] the frame's rotation, of which the rigid part
// cancels (C_RB nu + M_RB sigma = 0), leaving the added mass's Coriolis and centripetal force.
class Coriolis final : public ForceTerm {
 public:
  const char* name() const override { return "coriolis"; }
  void Add(const HullParameters& hull, const BodyVelocity& nu, double force[3]) const override;
};

// Terms by name. The defaults, in the order they act: "damping", "nonlinear_damping", "coriolis".
void RegisterForceTerm(const std::string& name, std::function<std::unique_ptr<ForceTerm>()> make);
std::unique_ptr<ForceTerm> MakeForceTerm(const std::string& name);  // null when unknown
std::vector<std::string> DefaultForceTerms();

}  // namespace flotilla

#endif  // FLOTILLA_FORCE_TERMS_H_
