// What a compiled mjModel no longer shows about its MJCF file, read from the file itself (and its
// includes, resolving default classes as MuJoCo 2.2.2 does): how many `user` values each geom was
// given (MuJoCo pads them with zeros) and the first numeric attribute holding NaN or inf (MuJoCo
// only warns, then compiles, e.g. a NaN body pos as 0).
#ifndef FLOTILLA_SCENE_MJCF_FACTS_H_
#define FLOTILLA_SCENE_MJCF_FACTS_H_

#include <map>
#include <string>
#include <vector>

namespace flotilla::internal {

struct MjcfFacts {
  // body name -> the number of user values of each of its geoms, in element order
  std::map<std::string, std::vector<int>> geom_user_counts;
  // e.g. "body 'usv3' attribute pos=\"nan 12 0\"", or "" when every number is finite
  std::string non_finite;
  // e.g. "include 'x.xml': is a FIFO, not a regular file": MuJoCo would block or misreport it
  std::string bad_include;
};

// Best effort: a file that does not parse gives no facts (MuJoCo's own parser reports it).
MjcfFacts ReadMjcfFacts(const std::string& path);

}  // namespace flotilla::internal

#endif  // FLOTILLA_SCENE_MJCF_FACTS_H_
