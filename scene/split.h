// Large fleets compiled in parts. MuJoCo 2.2.2 compiles a model in time that grows with the
// square of its size (mj_setConst solves with the mass matrix once per dof, tuples look up their
// objects by a linear scan) and its mjData holds a dense nu x nv actuator matrix: a 10,000-vessel
// scene takes minutes and gigabytes as one model. Vessels do not interact in MuJoCo (no contacts,
// no constraints), so a scene whose vessels are top-level bodies can be compiled as consecutive
// runs of them, each with the file's defaults, options, assets and includes and its own
// actuators; the <custom> section, which only Flotilla reads, is then read from the file.
#ifndef FLOTILLA_SCENE_SPLIT_H_
#define FLOTILLA_SCENE_SPLIT_H_

#include <mujoco/mujoco.h>

#include <optional>
#include <string>
#include <vector>

namespace flotilla::internal {

// One <custom> element as the compiled model holds it (a numeric padded to its size).
struct CustomElement {
  enum Kind { kNumeric, kText, kTuple };
  struct Item {
    std::string objtype, objname;
    double prm = 0;
  };
  Kind kind = kNumeric;
  std::string name;
  std::vector<double> numbers;  // kNumeric
  std::string text;             // kText
  std::vector<Item> items;      // kTuple
};

// every custom element, each kind in MuJoCo's id order (the file's order, includes in place)
using CustomSection = std::vector<CustomElement>;

CustomSection CustomOfModel(const mjModel* m);

struct SplitScene {
  std::vector<std::string> parts;  // MJCF texts, the file's top-level bodies in order across them
  int bodies = 0;                  // top-level bodies
  CustomSection custom;            // read from the file and its includes
};

// The file's text in parts of at most `bodies_per_part` top-level bodies, when it has more than
// `split_above` and nothing that may refer across bodies (sensors, tendons, equalities, contacts,
// keyframes, bodies or actuators in included files, a name used twice); nullopt otherwise, and
// the file is compiled whole (MuJoCo then reports what is wrong with it). Included files are
// found relative to `directory`. Throws std::runtime_error for a custom element MuJoCo would
// refuse (the message names it).
std::optional<SplitScene> Split(const std::string& text, const std::string& directory, int split_above,
                                int bodies_per_part);

}  // namespace flotilla::internal

#endif  // FLOTILLA_SCENE_SPLIT_H_
