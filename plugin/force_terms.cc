#include "flotilla/force_terms.h"

#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

namespace flotilla {

// each row subtracts its parts in the order of the equations, so that the sum of the terms
// rounds exactly as the one expression it replaces
void LinearDamping::Add(const HullParameters& p, const BodyVelocity& nu, double f[3]) const {
  f[0] = f[0] - p.d11 * nu.u;
  f[1] = f[1] - p.d22 * nu.v - p.d23 * nu.r;
  f[2] = f[2] - p.D32() * nu.v - p.d33 * nu.r;
}

void NonlinearDamping::Add(const HullParameters& p, const BodyVelocity& nu, double f[3]) const {
  if (!p.has_nonlinear_damping()) return;  // linear hulls: not even a -0
  const double au = std::fabs(nu.u), av = std::fabs(nu.v), ar = std::fabs(nu.r);
  f[0] -= (p.d11_u * au + p.d11_uu * nu.u * nu.u) * nu.u;
  f[1] -= (p.d22_v * av + p.d22_r * ar) * nu.v + (p.d23_v * av + p.d23_r * ar) * nu.r;
  f[2] -= (p.d32_v * av + p.d32_r * ar) * nu.v + (p.d33_v * av + p.d33_r * ar) * nu.r;
}

void Coriolis::Add(const HullParameters& p, const BodyVelocity& nu, double f[3]) const {
  const double u = nu.u, v = nu.v, r = nu.r;
  const double cu = -(p.m22 * v + p.m23 * r) * r;
  const double cv = p.m11 * u * r;
  const double cr = (p.m22 * v + p.m23 * r) * u - p.m11 * u * v;
  f[0] = f[0] - cu - p.m11 * (r * v);
  f[1] = f[1] - cv - p.m22 * (-r * u);
  f[2] = f[2] - cr - p.m23 * (-r * u);
}

namespace {
struct TermRegistry {
  std::mutex mutex;
  std::map<std::string, std::function<std::unique_ptr<ForceTerm>()>> makers;
};
TermRegistry& Terms() {
  static TermRegistry* registry = [] {
    auto* r = new TermRegistry;  // never destroyed: registrations may run during static destruction
    r->makers["damping"] = [] { return std::make_unique<LinearDamping>(); };
    r->makers["nonlinear_damping"] = [] { return std::make_unique<NonlinearDamping>(); };
    r->makers["coriolis"] = [] { return std::make_unique<Coriolis>(); };
    return r;
  }();
  return *registry;
}
}  // namespace

void RegisterForceTerm(const std::string& name, std::function<std::unique_ptr<ForceTerm>()> make) {
  TermRegistry& terms = Terms();
  std::lock_guard<std::mutex> lock(terms.mutex);
  if (!make || !terms.makers.emplace(name, std::move(make)).second) {
    throw std::invalid_argument("force term '" + name + "' is already registered or has no factory");
  }
}

std::unique_ptr<ForceTerm> MakeForceTerm(const std::string& name) {
  TermRegistry& terms = Terms();
  std::lock_guard<std::mutex> lock(terms.mutex);
  auto it = terms.makers.find(name);
  return it == terms.makers.end() ? nullptr : it->second();
}

std::vector<std::string> DefaultForceTerms() { return {"damping", "nonlinear_damping", "coriolis"}; }

}  // namespace flotilla
