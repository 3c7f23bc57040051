// A formation law that is not the paper's: a second-order gradient law. The hand point's
// acceleration is the angle potential's gradient on the relative positions and on the relative
// velocities, h'' = -k_P F_i(h) - k_D F_i(h'), with the hull's model terms cancelled. At the
// desired shape moving at the leaders' common velocity both gradients vanish, so the followers
// hold the shape; there is no switching term, so a disturbance leaves an error behind. Smooth:
// MuJoCo and the analytic model agree on it to round-off.
#include <flotilla/law_api.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>

namespace {

class GradientLaw final : public flotilla::FollowerController {
 public:
  GradientLaw(const flotilla::LawContext& c)
      : gradient_(c.formation.LocalGradientOf(c.agent)), model_(c.hull), k_P_(c.gains["k_P"]), k_D_(c.gains["k_D"]) {}

  int state_size() const override { return 0; }
  bool needs_relative_velocity() const override { return true; }

  flotilla::ControlInput Compute(const flotilla::FollowerObservation& obs, const double*, double*) const override {
    const flotilla::OwnState& s = obs.own;
    const flotilla::Vec2 a = -k_P_ * gradient_(obs.relative_position) - k_D_ * gradient_(obs.relative_velocity);
    // the acceleration in the body frame, as HandPointModel wants it
    const flotilla::Vec2 body(s.cos_psi * a.x() + s.sin_psi * a.y(), -s.sin_psi * a.x() + s.cos_psi * a.y());
    return model_.InputFor(s, body);
  }

  static flotilla::LawDefinition Definition() {
    flotilla::LawDefinition law;
    law.name = "gradient";
    law.gains = {"k_P", "k_D"};
    law.defaults = {1.0, 2.0};
    law.summary = "h'' = -k_P F_i(h) - k_D F_i(h'): a smooth gradient law without disturbance rejection";
    law.check = [](const flotilla::LawGains& g) -> std::string {
      for (const std::string& name : g.names()) {
        if (!(g[name] > 0) || !std::isfinite(g[name])) {
          std::ostringstream problem;
          problem << name << " = " << g[name] << " must be > 0";
          return problem.str();
        }
      }
      return "";
    };
    law.make = [](const flotilla::LawContext& c) { return std::make_unique<GradientLaw>(c); };
    return law;
  }

 private:
  flotilla::LocalGradient gradient_;
  flotilla::HandPointModel model_;
  double k_P_, k_D_;
};

}  // namespace

FLOTILLA_LAW_LIBRARY(registrar) { registrar.Add(GradientLaw::Definition()); }
