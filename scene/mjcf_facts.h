// What a compiled mjModel no longer shows about its MJCF file, read from the file itself (and its
// includes, resolving default classes as MuJoCo 2.2.2 does): how many `user` values each geom was
// given (MuJoCo pads them with zeros), which vessel type names each body's hull (the model keeps
// no class names) and the first numeric attribute holding NaN or inf (MuJoCo only warns, then
// compiles, e.g. a NaN body pos as 0).
#ifndef FLOTILLA_SCENE_MJCF_FACTS_H_
#define FLOTILLA_SCENE_MJCF_FACTS_H_

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "flotilla/scene.h"

namespace flotilla::internal {

struct MjcfFacts {
  // body name -> the number of user values of each of its geoms, in element order
  std::map<std::string, std::vector<int>> geom_user_counts;
  // body name -> its hull geom when the hull is given by name: the first of its geoms with hull
  // data is of a class (or inherits from the nearest one) that has "flotilla/hull/<class>/..."
  // numerics. A geom's own user= comes first, as it always did; bodies whose hull is the nine
  // numbers of user data are not listed.
  struct HullType {
    int geom = -1;     // among the body's geoms, in element order
    std::string type;  // the default class whose numerics give the hull
  };
  std::map<std::string, HullType> hull_types;
  std::set<std::string> classes;  // every default class of the file, for "did you mean"
  // element and problem, e.g. "default class 'x'" and "gives its geom user=\"...\" and also a
  // hull by name (...)": the same class with both forms is ambiguous, so neither wins silently
  std::pair<std::string, std::string> hull_conflict;
  // e.g. "body 'usv3' attribute pos=\"nan 12 0\"", or "" when every number is finite
  std::string non_finite;
  // a file MuJoCo would open that is there but not a regular file (a FIFO or device would block
  // it or read for ever): e.g. "mesh file='hull.stl' (opened as 'scenes/hull.stl')"
  std::string bad_file;
  // custom element name -> the include (its file= as written) that defines it: a value given in
  // its place would be a repeated name to MuJoCo
  std::map<std::string, std::string> included_custom;
};

// Of the file `path` whose text is `text` (includes resolve from path's directory). Best effort:
// a text that does not parse gives no facts (MuJoCo's own parser reports it).
MjcfFacts ReadMjcfFacts(const std::string& path, const std::string& text);

// The text with these custom elements in place of the file's (numerics with the numbers,
// texts with the text), added to its <custom> when it has none of that name. Throws
// std::runtime_error when the text does not parse.
std::string WithCustomElements(const std::string& text, const std::map<std::string, CustomValue>& elements);

}  // namespace flotilla::internal

#endif  // FLOTILLA_SCENE_MJCF_FACTS_H_
