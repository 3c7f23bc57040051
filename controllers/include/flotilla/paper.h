// The paper's gains (simulation section), for what writes scenes (flotilla generate) and tests.
// Scenes carry their own; models/paper_usv.xml carries the paper's vessel.
#ifndef FLOTILLA_PAPER_H_
#define FLOTILLA_PAPER_H_

#include "flotilla/controllers.h"

namespace flotilla::paper {

inline constexpr VelocityLaw::Gains kVelocityGains{3, 1.5, 0.15, 2};      // k k_P k_I gamma
inline constexpr NoVelocityLaw::Gains kNoVelocityGains{0.5, 5, 5, 5};    // k1 k2 k3 gamma

}  // namespace flotilla::paper

#endif  // FLOTILLA_PAPER_H_
