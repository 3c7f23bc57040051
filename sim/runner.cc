#include "flotilla/runner.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <cxxabi.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include "flotilla/fleet_footprints.h"
#include "flotilla/trajectory_reader.h"
#include "flotilla/trajectory_reader.h"

namespace flotilla {

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

namespace {
constexpr const char* kCsvHeader = "t,agent,role,x,y,psi,u,v,r,hx,hy,hx_des,hy_des,error,F,T,shape_error,gamma,F_saturated,T_saturated,separation,clearance\n";
}  // namespace

const char* TrajectoryCsvHeader() { return kCsvHeader; }

CsvRows::CsvRows(const Scene& scene) : formation_(scene.formation()), actuated_(scene.has_actuators()) {
  for (const Agent& a : scene.agents()) prefixes_.push_back("," + CsvField(a.name) + "," + ToString(a.role) + ",");
}

CsvDigest::CsvDigest(const Scene& scene) : rows_(scene) {
  hash_.Add(kCsvHeader);
  bytes_ = std::strlen(kCsvHeader);
}

void CsvDigest::WriteWithSeparation(double t, const std::vector<AgentSample>& samples, const FleetSeparation& separation) {
  buffer_.clear();
  rows_.Format(t, samples, separation, &buffer_);
  hash_.Add(buffer_);
  bytes_ += buffer_.size();
}

void CsvTrajectoryWriter::Put(std::string_view bytes) {
  file_.Write(bytes);
  bytes_ += bytes.size();
  hash_.Add(bytes);  // a checkpoint names the bytes it counts on, the summary the file it describes
}

CsvTrajectoryWriter::CsvTrajectoryWriter(const std::string& path, const Scene& scene)
    : file_(path), rows_(scene) {
  Put(kCsvHeader);
}

CsvTrajectoryWriter::CsvTrajectoryWriter(const std::string& path, const Scene& scene, const std::string& in_progress,
                                         long long resume_bytes, uint64_t resume_fnv1a64)
    : file_(path, in_progress, resume_bytes), rows_(scene) {
  if (resume_bytes < 0) {
    Put(kCsvHeader);
    return;
  }
  // FNV-1a's state is its value: the hash goes on from the prefix's, which the caller checked
  bytes_ = static_cast<uint64_t>(resume_bytes);
  hash_ = Fnv1a(resume_fnv1a64);
  file_.Cut(resume_bytes);
}

std::string CsvPrefixProblem(const std::string& path, uint64_t bytes, uint64_t fnv1a64) {
  const int fd = open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return std::string("cannot open it: ") + std::strerror(errno);
  struct stat st;
  std::string problem;
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    problem = "it is not a regular file";
  } else if (static_cast<uint64_t>(st.st_size) < bytes) {
    problem = "it holds " + std::to_string(st.st_size) + " bytes, fewer than the " + std::to_string(bytes) + " the checkpoint counted";
  } else {
    Fnv1a hash;
    std::string buffer(1 << 22, '\0');
    for (uint64_t at = 0; at < bytes && problem.empty();) {
      const ssize_t n = pread(fd, buffer.data(), std::min<uint64_t>(buffer.size(), bytes - at), static_cast<off_t>(at));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        problem = n < 0 ? std::string("cannot read it: ") + std::strerror(errno) : "it got shorter while read";
        break;
      }
      hash.Add(std::string_view(buffer.data(), static_cast<size_t>(n)));
      at += static_cast<uint64_t>(n);
    }
    if (problem.empty() && hash.value() != fnv1a64) {
      problem = "its first " + std::to_string(bytes) + " bytes are not those the checkpoint was written after (the file was changed)";
    }
  }
  close(fd);
  return problem;
}

double ShapeErrorOf(const Formation& formation, const std::vector<AgentSample>& samples, Eigen::VectorXd* h) {
  h->resize(static_cast<Eigen::Index>(2 * samples.size()));
  for (size_t a = 0; a < samples.size(); ++a) h->segment<2>(static_cast<Eigen::Index>(2 * a)) = samples[a].motion.hand_point;
  return formation.ShapeError(*h);
}

// x as printf's %.<precision>g writes it (std::to_chars promises the same text), without
// printf's cost: formatting was a tenth of a small run
void AppendG(std::string* out, double x, int precision) {
  char text[64];
  const auto [end, error] = std::to_chars(text, text + sizeof(text), x, std::chars_format::general, precision);
  if (error != std::errc()) throw std::logic_error("CSV field too long");
  out->append(text, static_cast<size_t>(end - text));
}

void CsvTrajectoryWriter::WriteWithSeparation(double t, const std::vector<AgentSample>& samples, const FleetSeparation& separation) {
  buffer_.clear();
  rows_.Format(t, samples, separation, &buffer_);
  Put(buffer_);
}

void CsvRows::Format(double t, const std::vector<AgentSample>& samples, const FleetSeparation& separation, std::string* out) {
  std::string& buffer_ = *out;
  std::string time, shape = ",", apart;
  AppendG(&time, t, 12);
  AppendG(&shape, ShapeErrorOf(formation_, samples, &hand_points_), 6);
  shape += ',';
  // the fleet's, on every row as the shape error is; empty when not known (or no obstacles)
  for (double d : {separation.vessels, separation.obstacles}) {
    apart += ',';
    if (!std::isnan(d)) AppendG(&apart, d, 9);
  }
  apart += '\n';
  for (size_t a = 0; a < samples.size(); ++a) {
    const AgentSample& s = samples[a];
    const AgentMotion& m = s.motion;
    buffer_ += time;
    buffer_ += prefixes_[a];
    // positions to 1e-6 m up to the 1e9 m allowed, the rest to 9 digits
    const std::pair<double, int> fields[13] = {{m.x, 15}, {m.y, 15}, {m.psi, 9}, {m.u, 9}, {m.v, 9}, {m.r, 9},
                                               {m.hand_point.x(), 15}, {m.hand_point.y(), 15}, {s.desired.x(), 15},
                                               {s.desired.y(), 15}, {s.error, 6}, {s.input.F, 6}, {s.input.T, 6}};
    for (int i = 0; i < 13; ++i) {
      if (i) buffer_ += ',';
      AppendG(&buffer_, fields[i].first, fields[i].second);
    }
    buffer_ += shape;
    if (s.gamma) AppendG(&buffer_, *s.gamma, 9);  // empty for leaders and laws without a switching gain
    if (actuated_) {
      buffer_ += s.F_saturated ? ",1" : ",0";
      buffer_ += s.T_saturated ? ",1" : ",0";
    } else {
      buffer_ += ",,";
    }
    buffer_ += apart;
  }
}

std::vector<double> LargestHandPointDeviation(Simulation& a, Simulation& b, long steps, const std::string& a_name,
                                              const std::string& b_name, const std::function<bool()>& stop) {
  std::vector<AgentSample> sa, sb;
  std::vector<double> deviation;
  auto step = [](Simulation& s, const std::string& name) {
    try {
      s.Step();
    } catch (const DivergenceError& e) {
      throw DivergenceError("the " + name + " run " + e.what());
    }
  };
  // from t = 0 on, so that the result always has one entry per agent
  for (long k = 0; k <= steps; ++k) {
    if (k > 0) {
      step(a, a_name);
      step(b, b_name);
    }
    if (stop && k % 100 == 0 && stop()) {
      char when[64];
      std::snprintf(when, sizeof(when), "interrupted at t = %g s", a.time());
      throw std::runtime_error(when);
    }
    a.Sample(&sa);
    b.Sample(&sb);
    deviation.resize(sa.size(), 0.0);
    for (size_t i = 0; i < sa.size(); ++i) {
      deviation[i] = std::max(deviation[i], (sa[i].motion.hand_point - sb[i].motion.hand_point).norm());
    }
  }
  return deviation;
}

const char* ToString(RunResult::Status status) {
  switch (status) {
    case RunResult::Status::kCompleted: return "completed";
    case RunResult::Status::kInterrupted: return "interrupted";
    case RunResult::Status::kDiverged: return "diverged";
    case RunResult::Status::kFailed: return "failed";
    case RunResult::Status::kCollided: return "collided";
  }
  return "?";
}

bool CollisionEvent::operator==(const CollisionEvent& o) const {
  auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  return a == o.a && b == o.b && same(start, o.start) && same(end, o.end) && same(deepest, o.deepest) && same(deepest_time, o.deepest_time);
}

namespace {

double SeparationOf(const NearPair& p) { return p.a >= 0 ? p.separation : std::numeric_limits<double>::quiet_NaN(); }

// The footprints at the committed state `motion`, time t: contacts opened, deepened and closed,
// near-miss encounters begun and ended, the closest approach; `credit` is the time this check
// stands for (a step, or a sample period), `of_all` asks for the fleet's closest pair too (into
// `separation`); time closer than `safety_distance` is counted.
// returns the first contact that began here (an index of the events), or -1
// `last_event`: each pair's latest contact (an index of the events), kept with them.
int CheckFootprints(const std::vector<AgentMotion>& motion, double t, double credit, double band, double safety_distance,
                    bool of_all, FleetFootprints* fleet, std::vector<NearPair>* near, RunnerState* state,
                    FleetSeparation* separation, std::map<std::pair<int, int>, size_t>* last_event) {
  int began = -1;
  for (size_t i = 0; i < motion.size(); ++i) fleet->Place(i, motion[i].x, motion[i].y, Heading(motion[i].cos_psi, motion[i].sin_psi));
  // pairs within the band, or the safety distance when it is wider
  fleet->Near(std::max(band, safety_distance), near);
  SafetyResult& safety = state->result.safety;
  std::vector<CollisionEvent>& events = safety.collisions;
  // contacts: both lists by pair, merged
  std::vector<int> open;
  size_t o = 0;
  auto pair_of = [&](int e) { return std::make_pair(events[static_cast<size_t>(e)].a, events[static_cast<size_t>(e)].b); };
  for (const NearPair& p : *near) {
    if (!(p.separation < 0)) continue;
    const std::pair<int, int> key(p.a, p.b);
    while (o < state->open_collisions.size() && pair_of(state->open_collisions[o]) < key) {
      events[static_cast<size_t>(state->open_collisions[o++])].end = t;  // apart now
    }
    if (o < state->open_collisions.size() && pair_of(state->open_collisions[o]) == key) {
      CollisionEvent& e = events[static_cast<size_t>(state->open_collisions[o])];
      if (-p.separation > e.deepest) {
        e.deepest = -p.separation;
        e.deepest_time = t;
      }
      open.push_back(state->open_collisions[o++]);
      continue;
    }
    // a new contact; the same collision as the pair's last one if that ended less than kDebounce ago
    const auto last = last_event->find(key);
    const double last_end = last == last_event->end() ? -INFINITY : events[last->second].end;
    if (!(t - last_end < SafetyResult::kDebounce)) ++safety.collision_count;
    (*last_event)[key] = events.size();
    events.push_back({p.a, p.b, t, std::numeric_limits<double>::quiet_NaN(), -p.separation, t});
    open.push_back(static_cast<int>(events.size() - 1));
    if (began < 0) began = open.back();
  }
  for (; o < state->open_collisions.size(); ++o) events[static_cast<size_t>(state->open_collisions[o])].end = t;
  std::sort(open.begin(), open.end(), [&](int x, int y) { return pair_of(x) < pair_of(y); });
  if (!open.empty()) safety.time_in_collision += credit;
  state->open_collisions = std::move(open);
  for (const NearPair& p : *near) {
    if (p.separation < safety_distance) {
      safety.time_below_safety += credit;
      break;
    }
  }
  // near-miss encounters, by pair
  if (band > 0) {
    std::vector<NearEncounter> now;
    size_t k = 0;
    // an encounter that left the band ends now
    auto ended = [&](const NearEncounter& e) {
      if (!e.touched) ++safety.near_misses;
      safety.encounters.push_back({e.a, e.b, e.start, t, e.cpa, e.tcpa, e.touched});
    };
    for (const NearPair& p : *near) {
      if (!(p.separation < band)) continue;  // within the safety distance only
      const std::pair<int, int> key(p.a, p.b);
      while (k < state->near.size() && std::make_pair(state->near[k].a, state->near[k].b) < key) ended(state->near[k++]);
      NearEncounter e{p.a, p.b, p.separation < 0, t, p.separation, t};
      if (k < state->near.size() && state->near[k].a == p.a && state->near[k].b == p.b) {
        const NearEncounter& was = state->near[k++];
        e.touched = e.touched || was.touched;
        e.start = was.start;
        if (!(p.separation < was.cpa)) e.cpa = was.cpa, e.tcpa = was.tcpa;
      }
      now.push_back(e);
    }
    for (; k < state->near.size(); ++k) ended(state->near[k]);
    state->near = std::move(now);
  }
  // the closest approach: of the pairs in the band, and at samples of all
  const int vessels = static_cast<int>(fleet->size());
  auto closer = [&](const NearPair& p) {
    ClosestApproach& c = p.b < vessels ? safety.closest : safety.obstacle_clearance;
    if (p.a >= 0 && p.separation < c.distance) c = {p.separation, t, p.a, p.b};
  };
  for (const NearPair& p : *near) closer(p);
  if (of_all) {
    const NearPair pair = fleet->Closest(), obstacle = fleet->ClosestObstacle();
    closer(pair);
    closer(obstacle);
    *separation = {SeparationOf(pair), SeparationOf(obstacle)};
  }
  return began;
}

}  // namespace

ClosestApproach ClosestPair(const std::vector<AgentSample>& samples) {
  ClosestApproach best;
  std::vector<size_t> order(samples.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t i, size_t j) { return samples[i].motion.x < samples[j].motion.x; });
  for (size_t i = 0; i < order.size(); ++i) {
    const AgentMotion& p = samples[order[i]].motion;
    for (size_t j = i + 1; j < order.size(); ++j) {
      const AgentMotion& q = samples[order[j]].motion;
      if (q.x - p.x >= best.distance) break;  // sorted by x: no nearer one further on
      const double d = std::hypot(q.x - p.x, q.y - p.y);
      if (d < best.distance) {
        best.distance = d;
        best.a = static_cast<int>(std::min(order[i], order[j]));
        best.b = static_cast<int>(std::max(order[i], order[j]));
      }
    }
  }
  return best;
}

RunResult RunSimulation(Simulation& simulation, const Scene& scene, const RunSettings& settings,
                        SampleSink* sink, const RunOptions& options) {
  ValidateRunSettings(settings);
  const size_t n = scene.agents().size();
  const size_t thresholds = settings.settle_thresholds.size();
  RunnerState state;
  if (options.resume) {
    state = *options.resume;
    const RunnerState& r = state;
    if (r.result.agents.size() != n || r.last_above_01.size() != n || r.last_above_001.size() != n ||
        r.previous_error.size() != n || r.settled_squares.size() != n || r.last_above_threshold.size() != n ||
        r.result.settle_thresholds != settings.settle_thresholds || r.step < 0 || r.step > StepCount(settings)) {
      throw std::invalid_argument("the runner state to resume from does not fit this scene and these settings");
    }
    for (const auto& t : r.last_above_threshold) {
      if (t.size() != thresholds) throw std::invalid_argument("the runner state to resume from does not fit these settings");
    }
    if (static_cast<double>(r.step) * settings.timestep != simulation.time()) {
      throw std::invalid_argument("the runner state to resume from is at another time than the simulation");
    }
    state.result.status = RunResult::Status::kCompleted;
    state.result.message.clear();
    state.result.signal = 0;
  } else {
    state.result.agents.resize(n);
    state.result.settling_time = settings.settling_time.value_or(settings.duration / 2);
    state.result.settle_thresholds = settings.settle_thresholds;
    state.late_from = settings.duration / 2;
    state.last_above_01.assign(n, -1);
    state.last_above_001.assign(n, -1);
    state.last_above_threshold.assign(n, std::vector<double>(thresholds, -1));
    state.previous_error.assign(n, 0);
    state.settled_squares.assign(n, 0);
    for (size_t a = 0; a < n; ++a) {
      state.result.agents[a].name = scene.agents()[a].name;
      state.result.agents[a].role = scene.agents()[a].role;
    }
  }
  RunResult& result = state.result;
  const long steps = StepCount(settings);
  const long every = SampleEvery(settings);
  std::vector<AgentSample> samples;
  Eigen::VectorXd hand_points;
  FleetFootprints fleet(scene.footprints());
  std::vector<Footprint> obstacles;
  for (const Scene::Obstacle& o : scene.obstacles()) obstacles.push_back(o.footprint);
  fleet.SetObstacles(std::move(obstacles));
  if (!options.resume) state.result.safety.obstacles = static_cast<long>(scene.obstacles().size());
  if (state.result.safety.obstacles != static_cast<long>(scene.obstacles().size())) {
    throw std::invalid_argument("the runner state to resume from has another number of obstacles than the scene");
  }
  std::vector<NearPair> near;
  const bool every_step = scene.collision_check() == Scene::CollisionCheck::kStep;
  // each pair's latest contact, from the record (a resumed run's too): the debounce's lookup
  std::map<std::pair<int, int>, size_t> last_event;
  for (size_t i = 0; i < state.result.safety.collisions.size(); ++i) {
    last_event[{state.result.safety.collisions[i].a, state.result.safety.collisions[i].b}] = i;
  }

  FleetSeparation separation;  // at the sample, from its check
  auto take_sample = [&](double t) {
    simulation.Sample(&samples);
    if (sink) sink->WriteWithSeparation(t, samples, separation);
    const bool settled = t >= result.settling_time;
    if (settled) ++state.settled_samples;
    for (size_t a = 0; a < n; ++a) {
      AgentSummary& s = result.agents[a];
      const AgentSample& x = samples[a];
      if (result.samples > 0) {
        s.iae += 0.5 * (t - state.previous_t) * (state.previous_error[a] + x.error);
        s.ise += 0.5 * (t - state.previous_t) * (state.previous_error[a] * state.previous_error[a] + x.error * x.error);
      }
      state.previous_error[a] = x.error;
      if (settled) state.settled_squares[a] += x.error * x.error;
      for (size_t k = 0; k < thresholds; ++k) {
        if (x.error >= settings.settle_thresholds[k]) state.last_above_threshold[a][k] = t;
      }
      s.final_error = x.error;
      s.max_error = std::max(s.max_error, x.error);
      if (x.error >= 0.1) state.last_above_01[a] = t;
      if (x.error >= 0.01) state.last_above_001[a] = t;
      s.peak_F = std::max(s.peak_F, std::fabs(x.input.F));
      s.peak_T = std::max(s.peak_T, std::fabs(x.input.T));
      s.peak_sway = std::max(s.peak_sway, std::fabs(x.motion.v));
      s.saturated_F += x.F_saturated ? 1 : 0;  // a count until the end
      s.saturated_T += x.T_saturated ? 1 : 0;
      s.filtered += x.safety.active ? 1 : 0;  // a count until the end
      s.max_slack = std::max(s.max_slack, x.safety.slack);
      if (x.gamma) {
        s.gamma_final = *x.gamma;
        s.gamma_max = std::max(s.gamma_max.value_or(*x.gamma), *x.gamma);
      }
    }
    state.previous_t = t;
    const ClosestApproach closest = ClosestPair(samples);
    if (closest.distance < result.closest.distance) {
      result.closest = closest;
      result.closest.time = t;
    }
    result.shape_error_final = ShapeErrorOf(scene.formation(), samples, &hand_points);
    if (t >= state.late_from) result.shape_error_late_max = std::max(result.shape_error_late_max, result.shape_error_final);
    ++result.samples;
    if (options.after_sample) options.after_sample(simulation);
  };
  const bool checkpoints = options.checkpoint && options.checkpoint_every > 0;
  // the first multiple of the interval after t (a whole number of intervals: no drift, no loop)
  auto next_after = [&](double t) {
    return std::isfinite(options.checkpoint_every) ? (std::floor(t / options.checkpoint_every * (1 + 1e-12)) + 1) * options.checkpoint_every
                                                   : options.checkpoint_every;
  };
  auto checkpoint_if_due = [&](bool now) {
    if (!checkpoints) return;
    if (!now && simulation.time() < state.next_checkpoint * (1 - 1e-12)) return;
    state.next_checkpoint = next_after(simulation.time());
    options.checkpoint(simulation, state);
  };
  if (options.resume) state.next_checkpoint = next_after(simulation.time());  // this run's interval, not the state's
  const bool stop_on_contact = scene.on_collision() == Scene::OnCollision::kStop;
  auto collided = [&](int event) {
    const CollisionEvent& e = result.safety.collisions[static_cast<size_t>(event)];
    const size_t b = static_cast<size_t>(e.b);
    char what[160];
    std::snprintf(what, sizeof(what), " at t = %g s (overlapping by %g m)", e.start, e.deepest);
    result.status = RunResult::Status::kCollided;
    result.message = "vessel '" + scene.agents()[static_cast<size_t>(e.a)].name + "' " +
                     (b < n ? "and vessel '" + scene.agents()[b].name + "' collided" : "hit obstacle '" + scene.obstacles()[b - n].name + "'") + what;
  };

  try {
    if (!options.resume) {
      const int began = CheckFootprints(simulation.motion(), 0.0, 0.0, scene.near_miss(), settings.safety_distance, true, &fleet, &near,
                                        &state, &separation, &last_event);
      take_sample(0.0);
      state.next_checkpoint = options.checkpoint_every;
      if (began >= 0 && stop_on_contact) collided(began);
    }
    while (state.step < steps && result.status != RunResult::Status::kCollided) {
      if (options.stop && options.stop->load()) {
        result.status = RunResult::Status::kInterrupted;
        result.message = "interrupted at t = " + std::to_string(simulation.time()) + " s";
        result.signal = options.stop->load();
        checkpoint_if_due(true);
        break;
      }
      simulation.Step();
      const long k = ++state.step;
      // the step's input, held over it: effort and peaks at every step, not only the samples'
      const std::vector<ControlInput>& in = simulation.step_inputs();
      const double h = settings.timestep;
      for (size_t a = 0; a < n && a < in.size(); ++a) {
        AgentSummary& s = result.agents[a];
        const double F = in[a].F, T = in[a].T;
        s.effort_F += std::fabs(F) * h;
        s.effort_T += std::fabs(T) * h;
        s.effort_F2 += F * F * h;
        s.effort_T2 += T * T * h;
        s.step_peak_F = std::max(s.step_peak_F, std::fabs(F));
        s.step_peak_T = std::max(s.step_peak_T, std::fabs(T));
      }
      const bool sample_now = k % every == 0 || k == steps;
      const double t = static_cast<double>(k) * settings.timestep;
      int began = -1;
      if (every_step || sample_now) {
        const double credit = every_step ? h : static_cast<double>(k % every == 0 ? every : k % every) * h;
        began = CheckFootprints(simulation.motion(), t, credit, scene.near_miss(), settings.safety_distance, sample_now, &fleet,
                                &near, &state, &separation, &last_event);
      }
      if (!sample_now && began >= 0 && stop_on_contact) {  // the last row shows the contact, with its separations
        separation = {SeparationOf(fleet.Closest()), SeparationOf(fleet.ClosestObstacle())};
      }
      if (sample_now || (began >= 0 && stop_on_contact)) take_sample(t);
      if (began >= 0 && stop_on_contact) {
        collided(began);
        break;
      }
      if (options.progress && simulation.time() >= state.next_progress) {
        options.progress(simulation.time(), settings.duration);
        state.next_progress += 0.5;
      }
      checkpoint_if_due(k == steps);
    }
    if (options.resume && state.step == steps && result.status == RunResult::Status::kCompleted) checkpoint_if_due(true);
  } catch (const DivergenceError& e) {
    result.status = RunResult::Status::kDiverged;
    result.message = e.what();
  } catch (const std::exception& e) {
    result.status = RunResult::Status::kFailed;
    char when[64];
    std::snprintf(when, sizeof(when), "failed at t = %g s: ", simulation.time());
    result.message = when + std::string(e.what());
  } catch (abi::__forced_unwind&) {
    throw;  // a thread being ended (pthread_exit, as Python ends its threads at exit): never swallowed
  } catch (...) {  // e.g. a user's law throwing something that is not a std::exception
    result.status = RunResult::Status::kFailed;
    char when[96];
    std::snprintf(when, sizeof(when), "failed at t = %g s: an exception that is not a std::exception", simulation.time());
    result.message = when;
  }
  result.end_time = simulation.time();
  // an encounter still in the band at the end counts as it stands (the state keeps it open, so a
  // run extended from this end's checkpoint counts it once, when it ends)
  for (const NearEncounter& e : state.near) {
    result.safety.near_misses += e.touched ? 0 : 1;
    result.safety.encounters.push_back({e.a, e.b, e.start, std::numeric_limits<double>::quiet_NaN(), e.cpa, e.tcpa, e.touched});
  }

  // settle time: the first sample after the last one at or above the threshold
  const double period = static_cast<double>(every) * settings.timestep;
  for (size_t a = 0; a < n; ++a) {
    AgentSummary& s = result.agents[a];
    auto settle = [&](double last_above, double threshold) -> std::optional<double> {
      if (s.final_error >= threshold) return std::nullopt;
      return last_above < 0 ? 0.0 : last_above + period;
    };
    s.settle_time_01 = settle(state.last_above_01[a], 0.1);
    s.settle_time_001 = settle(state.last_above_001[a], 0.01);
    s.settle_times.clear();
    for (size_t k = 0; k < thresholds; ++k) s.settle_times.push_back(settle(state.last_above_threshold[a][k], settings.settle_thresholds[k]));
    s.rms_settled = state.settled_samples > 0 ? std::sqrt(state.settled_squares[a] / static_cast<double>(state.settled_samples)) : 0;
    if (result.samples > 0) {
      s.saturated_F /= static_cast<double>(result.samples);
      s.saturated_T /= static_cast<double>(result.samples);
      s.filtered /= static_cast<double>(result.samples);
    }
  }
  return result;
}

}  // namespace flotilla
