// Reads trajectory.csv back as CsvTrajectoryWriter wrote it, sample by sample, strictly: the
// header must be this version's, every record whole, every number a number, every sample all
// agents in order at one time. What `flotilla replay` and `flotilla export` read; a file that is
// not all of a run (cut off, edited, another run's) is refused, never read in part.
#ifndef FLOTILLA_TRAJECTORY_READER_H_
#define FLOTILLA_TRAJECTORY_READER_H_

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "flotilla/hash.h"
#include "flotilla/simulation.h"

namespace flotilla {

// what is wrong with a trajectory file: the message names the file and the line
class TrajectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// one sample as the CSV holds it: the agents' rows (motion, desired point, error, inputs, γ,
// saturation) and the fleet's columns (NaN where a column is empty)
struct TrajectorySample {
  double t = 0;
  std::vector<AgentSample> agents;
  double shape_error = 0;
  double separation = std::numeric_limits<double>::quiet_NaN(), clearance = std::numeric_limits<double>::quiet_NaN();
};

class TrajectoryReader {
 public:
  // `names` and `roles`: the run's agents in order (its scene's or summary's); throws
  // TrajectoryError when the file cannot be opened, is not a regular file or has another header
  TrajectoryReader(const std::string& path, std::vector<std::string> names, std::vector<Role> roles);
  ~TrajectoryReader();
  TrajectoryReader(const TrajectoryReader&) = delete;
  TrajectoryReader& operator=(const TrajectoryReader&) = delete;

  // the next sample; false at the file's end after a whole sample. Throws TrajectoryError naming
  // the file and line for a cut-off record or sample and for any field that is not what the
  // writer writes.
  bool Next(TrajectorySample* sample);
  long samples() const { return samples_; }  // read so far
  // the bytes read so far and their FNV-1a: the whole file's once Next returned false
  uint64_t bytes() const { return bytes_; }
  uint64_t fnv1a64() const { return hash_.value(); }
  const std::string& path() const { return path_; }

 private:
  bool Line(std::string* line);  // false at the end of the file
  [[noreturn]] void Fail(const std::string& what) const;
  std::string path_;
  std::vector<std::string> names_;
  std::vector<Role> roles_;
  int fd_ = -1;
  std::string buffer_;
  std::vector<char> block_;
  size_t at_ = 0;
  bool eof_ = false;
  long line_ = 0, samples_ = 0;
  uint64_t bytes_ = 0;
  Fnv1a hash_;
  double previous_t_ = -std::numeric_limits<double>::infinity();
  std::string row_;
  std::vector<std::string_view> fields_;
  std::vector<std::string> fleet_;  // the sample's first row's shape_error, separation, clearance
};

// the header line CsvTrajectoryWriter writes, with its line break
const char* TrajectoryCsvHeader();

}  // namespace flotilla

#endif  // FLOTILLA_TRAJECTORY_READER_H_
