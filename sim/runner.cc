#include "flotilla/runner.h"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace flotilla {

CsvTrajectoryWriter::CsvTrajectoryWriter(const std::string& path, const Scene& scene) : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error("cannot write '" + path + "'");
  for (const Agent& a : scene.agents()) {
    names_.push_back(a.name);
    roles_.push_back(ToString(a.role));
  }
  std::fputs("t,agent,role,x,y,psi,u,v,r,hx,hy,hx_des,hy_des,error,F,T\n", file_);
  std::fflush(file_);
}

CsvTrajectoryWriter::~CsvTrajectoryWriter() {
  if (file_) std::fclose(file_);
}

void CsvTrajectoryWriter::Write(double t, const std::vector<AgentSample>& samples) {
  buffer_.clear();
  char row[512];
  for (size_t a = 0; a < samples.size(); ++a) {
    const AgentSample& s = samples[a];
    const AgentMotion& m = s.motion;
    const int n = std::snprintf(row, sizeof(row), "%.4f,%s,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g\n",
                                t, names_[a].c_str(), roles_[a].c_str(), m.x, m.y, m.psi, m.u, m.v, m.r, m.hand_point.x(),
                                m.hand_point.y(), s.desired.x(), s.desired.y(), s.error, s.input.F, s.input.T);
    buffer_.append(row, static_cast<size_t>(n));
  }
  // one write per sample: an interrupted run ends on a whole sample
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    throw std::runtime_error("writing '" + path_ + "' failed");
  }
}

void CsvTrajectoryWriter::Flush() { std::fflush(file_); }

std::vector<double> LargestHandPointDeviation(Simulation& a, Simulation& b, long steps) {
  std::vector<AgentSample> sa, sb;
  std::vector<double> deviation;
  for (long k = 1; k <= steps; ++k) {
    a.Step();
    b.Step();
    a.Sample(&sa);
    b.Sample(&sb);
    deviation.resize(sa.size(), 0.0);
    for (size_t i = 0; i < sa.size(); ++i) {
      deviation[i] = std::max(deviation[i], (sa[i].motion.hand_point - sb[i].motion.hand_point).norm());
    }
  }
  return deviation;
}

RunResult RunSimulation(Simulation& simulation, const Scene& scene, const RunSettings& settings,
                        SampleSink* sink, const RunOptions& options) {
  RunResult result;
  const size_t n = scene.agents().size();
  result.agents.resize(n);
  std::vector<double> last_above_01(n, -1), last_above_001(n, -1);
  for (size_t a = 0; a < n; ++a) {
    result.agents[a].name = scene.agents()[a].name;
    result.agents[a].role = scene.agents()[a].role;
  }
  const long steps = std::lround(settings.duration / settings.timestep);
  const long every = std::max(1L, std::lround(settings.sample_period / settings.timestep));
  std::vector<AgentSample> samples;
  double next_progress = 0;

  auto take_sample = [&](double t) {
    simulation.Sample(&samples);
    if (sink) sink->Write(t, samples);
    for (size_t a = 0; a < n; ++a) {
      AgentSummary& s = result.agents[a];
      const AgentSample& x = samples[a];
      s.final_error = x.error;
      s.max_error = std::max(s.max_error, x.error);
      if (x.error >= 0.1) last_above_01[a] = t;
      if (x.error >= 0.01) last_above_001[a] = t;
      s.peak_F = std::max(s.peak_F, std::fabs(x.input.F));
      s.peak_T = std::max(s.peak_T, std::fabs(x.input.T));
      s.peak_sway = std::max(s.peak_sway, std::fabs(x.motion.v));
    }
    ++result.samples;
    if (options.after_sample) options.after_sample(simulation);
  };

  take_sample(0.0);
  try {
    for (long k = 1; k <= steps; ++k) {
      if (options.stop && options.stop->load()) {
        result.status = RunResult::Status::kInterrupted;
        result.message = "interrupted at t = " + std::to_string(simulation.time()) + " s";
        break;
      }
      simulation.Step();
      if (k % every == 0 || k == steps) take_sample(static_cast<double>(k) * settings.timestep);
      if (options.progress && simulation.time() >= next_progress) {
        options.progress(simulation.time(), settings.duration);
        next_progress += 0.5;
      }
    }
  } catch (const std::runtime_error& e) {
    result.status = RunResult::Status::kDiverged;
    result.message = e.what();
  }
  result.end_time = simulation.time();

  // settle time: the first sample after the last one at or above the threshold
  const double period = static_cast<double>(every) * settings.timestep;
  for (size_t a = 0; a < n; ++a) {
    AgentSummary& s = result.agents[a];
    auto settle = [&](double last_above, double threshold) -> std::optional<double> {
      if (s.final_error >= threshold) return std::nullopt;
      return last_above < 0 ? 0.0 : last_above + period;
    };
    s.settle_time_01 = settle(last_above_01[a], 0.1);
    s.settle_time_001 = settle(last_above_001[a], 0.01);
  }
  return result;
}

}  // namespace flotilla
