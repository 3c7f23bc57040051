// Writes angle-rigid scenes of any size: points of a shape, grown into a triangulation one
// vertex at a time (each new vertex closes a triangle with two placed neighbours, which keeps
// the framework angle rigid: rank 2n - 4), leaders first.
#ifndef FLOTILLA_GENERATE_H_
#define FLOTILLA_GENERATE_H_

#include <cstdint>
#include <string>

namespace flotilla {

struct GenerateOptions {
  int vessels = 10;
  std::string shape = "lattice";  // lattice | ring | random
  int leaders = 0;  // 0: one per ten vessels (at least 2), spread out, so L_ff stays well conditioned
  uint64_t seed = 1;
  double spacing = 6.0;           // metres between neighbouring hand points
  std::string models_dir = "../models";  // as the scene file will find models/
  std::string vessel_type = "paper_usv";
};

// The scene's MJCF text. Throws std::invalid_argument on impossible options.
std::string GenerateScene(const GenerateOptions& options);

}  // namespace flotilla

#endif  // FLOTILLA_GENERATE_H_
