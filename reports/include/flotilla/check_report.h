// The check report (`flotilla check`, Python's Scene.check): what a scene's formation is and
// whether the paper's conditions hold.
#ifndef FLOTILLA_CHECK_REPORT_H_
#define FLOTILLA_CHECK_REPORT_H_

#include <nlohmann/json.hpp>
#include <string>

#include "flotilla/scene.h"

namespace flotilla {

// sup_t ||[δ_u, δ_v + l δ_r]||_inf for one vessel (errata 5), an upper bound from the
// disturbance's constant and amplitudes.
// `extra`: bounds of more body-frame loads [X, Y, N] (wind, waves), added axis by axis
double DisturbanceBound(const HullParameters& hull, const Disturbance& w, const double extra[3] = nullptr);
// bounds of the wind's and the waves' loads [X, Y, N] on a hull moving at `speed` over ground
void SeaForceBounds(const Scene& scene, const HullParameters& hull, double speed, double wind[3], double waves[3]);

// Simulates the start of the run as `run` would (default engine, the scene's settings, each law
// it has gains for): the first second, or for a large fleet the first kCheckVesselSteps / n
// steps (at least 3: a gain too large typically diverges within milliseconds), on all cores
// (results do not depend on them). Throws SceneError naming the vessel when that diverges (a
// gain, γ, v0 or velocity too large). Returns the simulated seconds.
double CheckFirstStep(const Scene& scene);
constexpr long kCheckVesselSteps = 500000;

// The whole report as JSON; the text form prints the same content. "guarantees" lists what does
// not hold: Theorem 1 or 2 (γ against the disturbance bound) or the internal-stability remark.
// `checked_seconds`: what CheckFirstStep simulated.
nlohmann::json CheckReport(const Scene& scene, double checked_seconds);
std::string CheckText(const nlohmann::json& report);

}  // namespace flotilla

#endif  // FLOTILLA_CHECK_REPORT_H_
