#include "flotilla/trajectory_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

namespace flotilla {
namespace {

constexpr size_t kFields = 22;  // the header's columns
constexpr size_t kBlock = 1 << 18;

}  // namespace

TrajectoryReader::TrajectoryReader(const std::string& path, std::vector<std::string> names, std::vector<Role> roles)
    : path_(path), names_(std::move(names)), roles_(std::move(roles)) {
  // O_NONBLOCK: a FIFO must not block the open; only a regular file is read
  fd_ = open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd_ < 0) throw TrajectoryError(path + ": cannot open it: " + std::strerror(errno));
  struct stat st;
  if (fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd_);
    fd_ = -1;
    throw TrajectoryError(path + ": not a regular file (a run's trajectory.csv is one)");
  }
  std::string header;
  std::string expected = TrajectoryCsvHeader();
  expected.pop_back();  // its line break
  if (!Line(&header) || header != expected) {
    close(fd_);
    fd_ = -1;
    throw TrajectoryError(path + ": line 1 is not the header this version writes (" + expected + ")");
  }
}

TrajectoryReader::~TrajectoryReader() {
  if (fd_ >= 0) close(fd_);
}

void TrajectoryReader::Fail(const std::string& what) const {
  throw TrajectoryError(path_ + ": line " + std::to_string(line_) + ": " + what);
}

bool TrajectoryReader::Line(std::string* line) {
  for (;;) {
    const size_t end = buffer_.find('\n', at_);
    if (end != std::string::npos) {
      line->assign(buffer_, at_, end - at_);
      if (!line->empty() && line->back() == '\r') line->pop_back();
      at_ = end + 1;
      ++line_;
      return true;
    }
    if (eof_) {
      if (at_ < buffer_.size()) {
        ++line_;
        Fail("cut off (no line break at its end): the file is truncated");
      }
      return false;
    }
    buffer_.erase(0, at_);
    at_ = 0;
    if (block_.empty()) block_.resize(kBlock);  // once: a resize per read would clear it every time
    ssize_t n;
    do {
      n = read(fd_, block_.data(), block_.size());
    } while (n < 0 && errno == EINTR);
    if (n < 0) throw TrajectoryError(path_ + ": cannot read it: " + std::strerror(errno));
    buffer_.append(block_.data(), static_cast<size_t>(n));
    hash_.Add(std::string_view(block_.data(), static_cast<size_t>(n)));
    bytes_ += static_cast<uint64_t>(n);
    eof_ = n == 0;
  }
}

bool TrajectoryReader::Next(TrajectorySample* sample) {
  const size_t n = names_.size();
  sample->agents.resize(n);
  for (size_t a = 0; a < n; ++a) {
    if (!Line(&row_)) {
      if (a == 0) return false;
      Fail("the file ends within the sample at t = " + std::to_string(sample->t) + " (" + std::to_string(a) + " of its " +
           std::to_string(n) + " agents): it is truncated");
    }
    // split: names are plain (the scene allows no commas or quotes in them)
    fields_.clear();
    size_t from = 0;
    for (;;) {
      const size_t comma = row_.find(',', from);
      fields_.emplace_back(row_.data() + from, (comma == std::string::npos ? row_.size() : comma) - from);
      if (comma == std::string::npos) break;
      from = comma + 1;
    }
    if (fields_.size() != kFields) Fail(std::to_string(fields_.size()) + " fields, not " + std::to_string(kFields));
    auto number = [&](size_t i, const char* what, double* x) {
      const std::string_view f = fields_[i];
      const auto [end, error] = std::from_chars(f.data(), f.data() + f.size(), *x);
      if (f.empty() || error != std::errc() || end != f.data() + f.size() || !std::isfinite(*x)) {
        Fail(std::string(what) + " is '" + std::string(f) + "', not a finite number");
      }
    };
    auto optional = [&](size_t i, const char* what) {
      double x = std::numeric_limits<double>::quiet_NaN();
      if (!fields_[i].empty()) number(i, what, &x);
      return x;
    };
    if (fields_[1] != names_[a]) {
      Fail("agent '" + std::string(fields_[1]) + "' where the run's agent " + std::to_string(a) + " is '" + names_[a] +
           "': the file is not this run's");
    }
    if (a < roles_.size() && fields_[2] != ToString(roles_[a])) {
      Fail("role '" + std::string(fields_[2]) + "' of " + names_[a] + ", who is a " + ToString(roles_[a]) + " in the run");
    }
    double t = 0;
    number(0, "t", &t);
    if (a == 0) {
      if (!(t > previous_t_)) Fail("t = " + std::string(fields_[0]) + " does not come after the sample before");
      sample->t = t;
      number(16, "shape_error", &sample->shape_error);
      sample->separation = optional(20, "separation");
      sample->clearance = optional(21, "clearance");
      fleet_.assign({std::string(fields_[16]), std::string(fields_[20]), std::string(fields_[21])});
    } else if (t != sample->t) {
      Fail("t = " + std::string(fields_[0]) + " within the sample at t = " + std::to_string(sample->t));
    } else if (fields_[16] != fleet_[0] || fields_[20] != fleet_[1] || fields_[21] != fleet_[2]) {
      Fail("the fleet's columns (shape_error, separation, clearance) differ from the sample's first row");
    }
    AgentSample& s = sample->agents[a];
    AgentMotion& m = s.motion;
    double hx = 0, hy = 0, dx = 0, dy = 0;
    const std::pair<double*, const char*> values[13] = {{&m.x, "x"},   {&m.y, "y"},   {&m.psi, "psi"},       {&m.u, "u"},
                                                        {&m.v, "v"},   {&m.r, "r"},   {&hx, "hx"},           {&hy, "hy"},
                                                        {&dx, "hx_des"}, {&dy, "hy_des"}, {&s.error, "error"}, {&s.input.F, "F"},
                                                        {&s.input.T, "T"}};
    for (size_t i = 0; i < 13; ++i) number(3 + i, values[i].second, values[i].first);
    m.hand_point = Vec2(hx, hy);
    s.desired = Vec2(dx, dy);
    const double gamma = optional(17, "gamma");
    s.gamma = std::isnan(gamma) ? std::nullopt : std::optional<double>(gamma);
    for (size_t i : {size_t{18}, size_t{19}}) {
      if (fields_[i] != "" && fields_[i] != "0" && fields_[i] != "1") Fail(std::string(i == 18 ? "F" : "T") + "_saturated is not 0, 1 or empty");
    }
    s.F_saturated = fields_[18] == "1";
    s.T_saturated = fields_[19] == "1";
  }
  previous_t_ = sample->t;
  ++samples_;
  return true;
}

}  // namespace flotilla
