#include "flotilla/figures.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace flotilla {
namespace {

// a run is read thinned to about this many samples (every stride-th, the last one kept)
constexpr size_t kMaxSamples = 1000;
// above this many followers their curves are drawn alike, with the largest on top
constexpr size_t kMaxLabelledCurves = 8;

const char* const kFormats[] = {"png", "svg", "pdf"};
const char* const kRunFigures[] = {"trajectories", "errors", "errors_log", "inputs", "sway", "gamma", "shape_error", "saturation",
                                   "separation"};

// matplotlib's tab10 without its red, which the paper gives the leaders
const char* const kCurveColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr const char* kLeaderColour = "#d62728";
constexpr const char* kFollowerColour = "#1f77b4";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FigureError(path + ": cannot be read (" + std::strerror(errno) + ")");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw FigureError(path + ": read failed");
  return s.str();
}

// the fields of one CSV record starting at `at` (quoted fields may hold line breaks); false when
// the text ends before the record's line break
bool NextRecord(const std::string& text, size_t* at, std::vector<std::string>* fields) {
  fields->clear();
  std::string field;
  bool quoted = false;
  for (size_t i = *at; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields->push_back(field);
      field.clear();
    } else if (c == '\n') {
      fields->push_back(field);
      *at = i + 1;
      return true;
    } else if (c != '\r') {
      field += c;
    }
  }
  return false;
}

bool ParseNumber(const std::string& text, double* x) {
  if (text.empty()) return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *x);
  return error == std::errc() && end == text.data() + text.size();
}

std::string Quote(const std::string& s) {  // a gnuplot single-quoted string
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string Num(double x) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", x);
  return text;
}

std::vector<size_t> Followers(const RunRecord& run) {
  std::vector<size_t> f;
  for (size_t a = 0; a < run.agents(); ++a) {
    if (!run.leader[a]) f.push_back(a);
  }
  return f;
}

// one curve per agent in a data block, blank lines between them: t, value
std::string TimeBlock(const std::string& name, const RunRecord& run, const std::vector<size_t>& agents,
                      const std::vector<double>& values) {
  std::string out = "$" + name + " << EOD\n";
  for (size_t a : agents) {
    for (size_t k = 0; k < run.samples(); ++k) out += Num(run.t[k]) + " " + Num(values[k * run.agents() + a]) + "\n";
    out += "\n\n";  // a data set per agent: `index i` picks one
  }
  return out + "EOD\n";
}

// the largest value over the agents at each kept sample
std::string MaxBlock(const std::string& name, const RunRecord& run, const std::vector<size_t>& agents, const std::vector<double>& values) {
  std::string out = "$" + name + " << EOD\n";
  for (size_t k = 0; k < run.samples(); ++k) {
    double m = 0;
    for (size_t a : agents) m = std::max(m, values[k * run.agents() + a]);
    out += Num(run.t[k]) + " " + Num(m) + "\n";
  }
  return out + "EOD\n";
}

// how gnuplot writes each format: 3.5 in wide (a column of a two-column paper), 8 pt text
std::string Terminal(const std::string& format, double height_in) {
  const std::string h = Num(height_in);
  if (format == "png") {
    return "set terminal pngcairo enhanced size 1050," + std::to_string(static_cast<int>(std::lround(300 * height_in))) +
           " font 'DejaVu Sans,24' linewidth 2.5 rounded\n";
  }
  if (format == "svg") {
    return "set terminal svg enhanced size 504," + std::to_string(static_cast<int>(std::lround(144 * height_in))) +
           " font 'DejaVu Sans,11' linewidth 1.2 rounded\n";
  }
  return "set terminal pdfcairo enhanced size 3.5in," + h + "in font 'DejaVu Sans,8' linewidth 1.2 rounded\n";
}

const std::string kCommon =
    "set encoding utf8\n"
    "set grid lc rgb '#e5e5e5' lw 1\n"
    "set border lw 1 lc rgb '#333333'\n"
    "set tics nomirror out\n"
    "set key samplen 2 spacing 1.1\n";

std::string ThresholdLines(const RunRecord& run) {
  std::string out;
  int tag = 1;
  for (double th : run.thresholds) {
    out += "set arrow " + std::to_string(tag) + " from graph 0, first " + Num(th) + " to graph 1, first " + Num(th) +
           " nohead dt 2 lw 1 lc rgb '#777777' front\n";
    out += "set label " + std::to_string(tag) + " " + Quote(Num(th) + " m") + " at graph 0.99, first " + Num(th) +
           " right offset 0,0.6 tc rgb '#555555' front\n";
    ++tag;
  }
  return out;
}

// plot clauses for a per-follower quantity in block `block`: each labelled, or all alike with the
// largest (block `block`_MAX) on top
std::string FollowerCurves(const RunRecord& run, const std::string& block, bool with_max) {
  const std::vector<size_t> f = Followers(run);
  std::string out;
  if (f.size() <= kMaxLabelledCurves) {
    for (size_t i = 0; i < f.size(); ++i) {
      out += std::string(i ? ", " : "") + "$" + block + " index " + std::to_string(i) + " with lines lw 1.2 lc rgb '" +
             kCurveColours[i % 9] + "' title " + Quote(run.names[f[i]]) + " noenhanced";
    }
    return out;
  }
  out = "$" + block + " with lines lw 0.5 lc rgb '#a6c8e8' title " + Quote("each follower (" + std::to_string(f.size()) + ")");
  if (with_max) out += ", $" + block + "_MAX with lines lw 1.4 lc rgb '#08306b' title 'largest'";
  return out;
}

struct Script {
  std::string data, body;  // the data blocks once, then the figure, drawn once per format
  double height_in = 2.5;
};

Script TrajectoriesScript(const RunRecord& run) {
  Script s;
  const size_t n = run.agents(), last = run.samples() - 1;
  // the ranges of the hand points, padded, and a canvas as tall as equal scales need
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (size_t i = 0; i < run.hx.size(); ++i) {
    x0 = std::min(x0, run.hx[i]);
    x1 = std::max(x1, run.hx[i]);
    y0 = std::min(y0, run.hy[i]);
    y1 = std::max(y1, run.hy[i]);
  }
  const double pad = 0.05 * std::max({x1 - x0, y1 - y0, 1e-6});
  x0 -= pad, x1 += pad, y0 -= pad, y1 += pad;
  s.height_in = std::clamp(2.7 * (y1 - y0) / (x1 - x0) + 1.2, 2.0, 4.8);
  std::string leaders = "$LEADERS << EOD\n", followers = "$FOLLOWERS << EOD\n";
  for (size_t a = 0; a < n; ++a) {
    std::string& out = run.leader[a] ? leaders : followers;
    for (size_t k = 0; k < run.samples(); ++k) out += Num(run.hx[k * n + a]) + " " + Num(run.hy[k * n + a]) + "\n";
    out += "\n";
  }
  s.data += leaders + "EOD\n" + followers + "EOD\n";
  std::string start = "$START << EOD\n", end = "$END << EOD\n";
  for (size_t a = 0; a < n; ++a) {
    start += Num(run.hx[a]) + " " + Num(run.hy[a]) + "\n";
    end += Num(run.hx[last * n + a]) + " " + Num(run.hy[last * n + a]) + "\n";
  }
  s.data += start + "EOD\n" + end + "EOD\n";
  // the formation (its triangles) at four instants, light to dark
  const size_t instants[4] = {0, last / 3, 2 * last / 3, last};
  const char* shades[4] = {"#d9d9d9", "#b0b0b0", "#808080", "#404040"};
  std::string plot = "plot ";
  for (int i = 0; i < 4; ++i) {
    const size_t k = instants[i];
    std::string block = "$FORMATION" + std::to_string(i) + " << EOD\n";
    for (const std::vector<int>& tri : run.triangles) {
      for (int c = 0; c <= 3; ++c) {
        const size_t a = static_cast<size_t>(tri[c % 3]);
        block += Num(run.hx[k * n + a]) + " " + Num(run.hy[k * n + a]) + "\n";
      }
      block += "\n";
    }
    s.data += block + "EOD\n";
    if (!run.triangles.empty()) {
      char title[64];
      std::snprintf(title, sizeof(title), "t = %.3g s", run.t[k]);
      plot += "$FORMATION" + std::to_string(i) + " with lines lw 0.8 lc rgb '" + shades[i] + "' title " + Quote(title) + ", ";
    }
  }
  if (!run.obstacles.empty()) {
    std::string block = "$OBSTACLES << EOD\n";
    for (const auto& outline : run.obstacles) {
      for (size_t i = 0; i <= outline.size(); ++i) {
        const auto& q = outline[i % outline.size()];
        block += Num(q.first) + " " + Num(q.second) + "\n";
      }
      block += "\n";
    }
    s.data += block + "EOD\n";
    plot += "$OBSTACLES with filledcurves closed fs solid 0.5 noborder lc rgb '#8c7b63' title 'obstacles', ";
  }
  plot += "$FOLLOWERS with lines lw 1.2 lc rgb '" + std::string(kFollowerColour) + "' title 'followers', ";
  plot += "$LEADERS with lines lw 1.2 lc rgb '" + std::string(kLeaderColour) + "' title 'leaders', ";
  plot += "$START with points pt 6 ps 1.1 lc rgb 'black' title 'start', ";
  plot += "$END with points pt 7 ps 1.1 lc rgb 'black' title 'end'\n";
  s.body = "set size ratio -1\nset xrange [" + Num(x0) + ":" + Num(x1) + "]\nset yrange [" + Num(y0) + ":" + Num(y1) +
           "]\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset key outside below center horizontal maxrows 2 width -2\n" + plot;
  return s;
}

// a logarithmic axis needs a positive value to show
bool AnyPositive(const RunRecord& run, const std::vector<size_t>& agents, const std::vector<double>& values) {
  for (size_t k = 0; k < run.samples(); ++k) {
    for (size_t a : agents) {
      if (values[k * run.agents() + a] > 0) return true;
    }
  }
  return false;
}

Script ErrorsScript(const RunRecord& run, bool logarithmic) {
  Script s;
  const std::vector<size_t> f = Followers(run);
  logarithmic = logarithmic && AnyPositive(run, f, run.error);  // else linear: all errors are 0
  s.data = TimeBlock("E", run, f, run.error);
  if (f.size() > kMaxLabelledCurves) s.data += MaxBlock("E_MAX", run, f, run.error);
  s.body = "set xlabel 't [s]'\nset ylabel 'tracking error |h_i - h_i^*| [m]'\nset key top right\n" + ThresholdLines(run);
  if (logarithmic) s.body += "set logscale y\nset format y '10^{%L}'\n";
  s.body += "plot " + FollowerCurves(run, "E", true) + "\n";
  return s;
}

Script InputsScript(const RunRecord& run) {
  Script s;
  s.height_in = 3.6;
  const std::vector<size_t> f = Followers(run);
  s.data = TimeBlock("F", run, f, run.F) + TimeBlock("T", run, f, run.T);
  s.body = "set multiplot layout 2,1\nset key top right\nset ylabel 'surge force F [N]'\nunset xlabel\nset format x ''\n"
           "plot " + FollowerCurves(run, "F", false) + "\n"
           "set ylabel 'yaw moment T [N m]'\nset xlabel 't [s]'\nset format x '%g'\nunset key\n"
           "plot " + FollowerCurves(run, "T", false) + "\nunset multiplot\n";
  return s;
}

Script PerFollowerScript(const RunRecord& run, const std::vector<double>& values, const std::string& ylabel) {
  Script s;
  const std::vector<size_t> f = Followers(run);
  s.data = TimeBlock("V", run, f, values);
  if (f.size() > kMaxLabelledCurves) s.data += MaxBlock("V_MAX", run, f, values);
  s.body = "set xlabel 't [s]'\nset ylabel " + Quote(ylabel) + "\nset key top right\nplot " + FollowerCurves(run, "V", false) + "\n";
  return s;
}

Script ShapeErrorScript(const RunRecord& run) {
  Script s;
  s.data = "$S << EOD\n";
  for (size_t k = 0; k < run.samples(); ++k) s.data += Num(run.t[k]) + " " + Num(run.shape_error[k]) + "\n";
  s.data += "EOD\n";
  const bool logarithmic = *std::max_element(run.shape_error.begin(), run.shape_error.end()) > 0;
  s.body = std::string("set xlabel 't [s]'\nset ylabel 'shape error [rad]'\n") +
           (logarithmic ? "set logscale y\nset format y '10^{%L}'\n" : "") + "unset key\n"
           "plot $S with lines lw 1.2 lc rgb '" + std::string(kFollowerColour) + "'\n";
  return s;
}

Script SaturationScript(const RunRecord& run) {
  Script s;
  const std::vector<size_t> f = Followers(run);
  s.data = "$SAT << EOD\n";
  for (size_t k = 0; k < run.samples(); ++k) {
    double sf = 0, st = 0;
    for (size_t a : f) {
      sf += run.F_saturated[k * run.agents() + a];
      st += run.T_saturated[k * run.agents() + a];
    }
    const double count = std::max<double>(1, static_cast<double>(f.size()));
    s.data += Num(run.t[k]) + " " + Num(sf / count) + " " + Num(st / count) + "\n";
  }
  s.data += "EOD\n";
  s.body = "set xlabel 't [s]'\nset ylabel 'followers saturated'\nset yrange [0:1.05]\nset key top right\n"
           "plot $SAT using 1:2 with steps lw 1.2 lc rgb '#1f77b4' title 'F at its limit', "
           "$SAT using 1:3 with steps lw 1.2 dt 2 lc rgb '#ff7f0e' title 'T at its limit'\n";
  return s;
}

// The closest footprints over time: two vessels', a vessel's from an obstacle, the safety
// distance dashed and contact (0 m) dotted.
Script SeparationScript(const RunRecord& run) {
  Script s;
  bool obstacles = false;
  double top = run.safety_distance;
  s.data = "$D << EOD\n";
  for (size_t k = 0; k < run.samples(); ++k) {
    const double v = run.separation[k], o = run.clearance[k];
    obstacles = obstacles || std::isfinite(o);
    for (double d : {v, o}) {
      if (std::isfinite(d)) top = std::max(top, d);
    }
    s.data += Num(run.t[k]) + " " + (std::isfinite(v) ? Num(v) : "NaN") + " " + (std::isfinite(o) ? Num(o) : "NaN") + "\n";
  }
  s.data += "EOD\n";
  s.body = "set xlabel 't [s]'\nset ylabel 'closest footprints [m]'\nset key top right\nset datafile missing 'NaN'\n"
           "set yrange [*:" + Num(1.05 * top + 0.05) + "]\n"
           "plot $D using 1:2 with lines lw 1.2 lc rgb '#1f77b4' title 'between vessels'";
  if (obstacles) s.body += ", $D using 1:3 with lines lw 1.2 lc rgb '#ff7f0e' title 'from obstacles'";
  if (run.safety_distance > 0) {
    s.body += ", " + Num(run.safety_distance) + " with lines lw 1 dt 2 lc rgb '#444444' title 'safety distance'";
  }
  s.body += ", 0 with lines lw 1 dt 3 lc rgb '#d62728' title 'contact'\n";
  return s;
}

Script RunScript(const RunRecord& run, const std::string& name) {
  if (name == "trajectories") return TrajectoriesScript(run);
  if (name == "errors") return ErrorsScript(run, false);
  if (name == "errors_log") return ErrorsScript(run, true);
  if (name == "inputs") return InputsScript(run);
  if (name == "sway") return PerFollowerScript(run, run.v, "sway speed v [m/s]");
  if (name == "gamma") return PerFollowerScript(run, run.gamma_value, "switching gain γ_i");
  if (name == "shape_error") return ShapeErrorScript(run);
  if (name == "saturation") return SaturationScript(run);
  if (name == "separation") return SeparationScript(run);
  throw std::logic_error("no figure named " + name);
}

Script ComparisonScript(const std::vector<RunRecord>& runs, bool logarithmic) {
  Script s;
  size_t curves = 0;
  for (const RunRecord& r : runs) curves += Followers(r).size();
  if (curves == 0) throw FigureError("the runs have no followers whose errors could be compared");
  const bool each = curves <= kMaxLabelledCurves;
  std::string plot = "plot ";
  for (size_t i = 0; i < runs.size(); ++i) {
    const RunRecord& r = runs[i];
    const std::vector<size_t> f = Followers(r);
    const std::string block = "R" + std::to_string(i);
    const std::string colour = kCurveColours[i % 9];
    if (each) {
      s.data += TimeBlock(block, r, f, r.error);
      for (size_t j = 0; j < f.size(); ++j) {
        plot += "$" + block + " index " + std::to_string(j) + " with lines lw 1.2 dt " + std::to_string(j % 5 + 1) + " lc rgb '" +
                colour + "' title " + Quote(r.label + ": " + r.names[f[j]]) + " noenhanced, ";
      }
    } else {
      s.data += MaxBlock(block, r, f, r.error);
      plot += "$" + block + " with lines lw 1.2 lc rgb '" + colour + "' title " + Quote(r.label + ", largest") + " noenhanced, ";
    }
  }
  plot.resize(plot.size() - 2);
  bool positive = false;
  for (const RunRecord& r : runs) positive = positive || AnyPositive(r, Followers(r), r.error);
  logarithmic = logarithmic && positive;
  s.height_in = 3.1;
  s.body = "set xlabel 't [s]'\nset ylabel 'tracking error [m]'\nset key outside below center maxcols 2\n" + ThresholdLines(runs[0]);
  if (logarithmic) s.body += "set logscale y\nset format y '10^{%L}'\n";
  s.body += plot + "\n";
  return s;
}

// writes `text` to a new temporary file; returns its path
std::string TemporaryFile(const std::string& text, const char* what) {
  std::string path = (std::filesystem::temp_directory_path() / ("flotilla-figure-XXXXXX")).string();
  const int fd = mkstemp(path.data());
  if (fd < 0) throw FigureError(std::string("cannot create a temporary file for ") + what + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      std::remove(path.c_str());
      throw FigureError(std::string("cannot write a temporary file for ") + what + ": " + std::strerror(e));
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    const int e = errno;
    std::remove(path.c_str());
    throw FigureError(std::string("cannot write a temporary file for ") + what + ": " + std::strerror(e));
  }
  return path;
}

struct Process {
  pid_t pid = -1;
  std::string script, messages;  // temporary files: gnuplot's input and its stderr
  ~Process() {
    if (pid > 0) {  // not waited for (an error on the way): it must not outlive us
      kill(-pid, SIGKILL);
      while (waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
      }
    }
    if (!script.empty()) std::remove(script.c_str());
    if (!messages.empty()) std::remove(messages.c_str());
  }
};

void Start(const std::string& gnuplot, const std::string& text, Process* p) {
  p->script = TemporaryFile(text, "gnuplot's script");
  p->messages = TemporaryFile("", "gnuplot's messages");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, p->messages.c_str(), O_WRONLY | O_APPEND, 0);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // -d: none of the user's ~/.gnuplot (the same data make the same figure); a process group of
  // its own: a Ctrl-C at the terminal is ours to handle, not gnuplot's to die of
  std::vector<std::string> args = {gnuplot, "-d", p->script};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  const int error = posix_spawn(&p->pid, gnuplot.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) {
    p->pid = -1;
    throw FigureError("cannot start " + gnuplot + ": " + std::strerror(error));
  }
}

// how long gnuplot may take for all of a run's figures together: FLOTILLA_GNUPLOT_TIMEOUT_S,
// else 120 s (a figure of 100,000 vessels' curves takes about 12 s)
double GnuplotTimeout() {
  const char* text = std::getenv("FLOTILLA_GNUPLOT_TIMEOUT_S");
  if (!text) return 120;
  char* end = nullptr;
  const bool decimal = *text && std::strspn(text, "0123456789.eE+-") == std::strlen(text);  // no blanks, no hex
  const double seconds = decimal ? std::strtod(text, &end) : 0;
  if (!decimal || end == text || *end != '\0' || !(seconds > 0) || seconds > 1e6) {
    throw FigureError(std::string("cannot make figures: FLOTILLA_GNUPLOT_TIMEOUT_S='") + text +
                      "' is not a time limit: give a decimal number of seconds, more than 0 and at most 1e6 (default 120)");
  }
  return seconds;
}

// waits until `deadline` at most (`timeout` s from the start; then gnuplot and what it started
// are killed); "" or what went wrong, with gnuplot's own words; the axes of each figure it drew
using Clock = std::chrono::steady_clock;
Clock::time_point Deadline(double timeout) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
}

std::string Finish(Process* p, const std::string& figures, std::vector<FigureJob>* jobs, Clock::time_point deadline,
                   double timeout) {
  int status = 0;
  std::chrono::microseconds pause(200);
  for (;;) {
    const pid_t done = waitpid(p->pid, &status, WNOHANG);
    if (done == p->pid) break;
    if (done < 0 && errno != EINTR) return "waiting for gnuplot failed: " + std::string(std::strerror(errno));
    if (Clock::now() > deadline) {
      kill(-p->pid, SIGKILL);  // its process group: gnuplot's own children too
      while (waitpid(p->pid, &status, 0) < 0 && errno == EINTR) {
      }
      p->pid = -1;
      char limit[32];
      std::snprintf(limit, sizeof(limit), "%g", timeout);
      return "gnuplot did not finish the figures " + figures + " within " + limit +
             " s and was stopped (FLOTILLA_GNUPLOT_TIMEOUT_S sets the limit)";
    }
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds(20000));
  }
  p->pid = -1;
  std::string said;
  try {
    said = ReadFile(p->messages);
  } catch (const FigureError&) {
  }
  std::istringstream lines(said);
  std::string line, other;
  while (std::getline(lines, line)) {
    if (line.rfind("FLOTILLA_AXES ", 0) == 0) {
      std::istringstream in(line.substr(14));
      size_t index = 0;
      FigureAxes a;
      in >> index >> a.term_x_min >> a.term_x_max >> a.term_y_min >> a.term_y_max >> a.x_min >> a.x_max >> a.y_min >> a.y_max;
      if (in && index < jobs->size()) (*jobs)[index].axes = a;
    } else if (!line.empty() && other.size() < 2000) {
      other += line + "\n";
    }
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return "gnuplot failed on the figures " + figures + (other.empty() ? std::string() : ":\n" + other);
  }
  return "";
}

// figure `index` of a gnuplot process's several, from gnuplot's defaults, in each format
std::string FullScript(const Script& s, size_t index, const std::vector<std::string>& formats, const std::vector<std::string>& paths) {
  std::string text = "reset\n" + kCommon + s.data;
  for (size_t i = 0; i < formats.size(); ++i) {
    text += Terminal(formats[i], s.height_in) + "set output " + Quote(paths[i]) + "\n" + s.body + "unset output\n";
    if (i == 0) {
      text += "set print '-'\nprint sprintf('FLOTILLA_AXES " + std::to_string(index) +
              " %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g', GPVAL_TERM_XMIN, GPVAL_TERM_XMAX, "
              "GPVAL_TERM_YMIN, GPVAL_TERM_YMAX, GPVAL_X_MIN, GPVAL_X_MAX, GPVAL_Y_MIN, GPVAL_Y_MAX)\n";
    }
  }
  return text;
}

// a file as gnuplot's terminal ends it: a PNG's IEND chunk, a PDF's %%EOF, an SVG's </svg>
bool Whole(const std::string& format, const std::string& bytes) {
  auto ends_with = [&](const std::string& tail) {
    size_t end = bytes.size();
    while (end > 0 && std::isspace(static_cast<unsigned char>(bytes[end - 1]))) --end;
    return end >= tail.size() && bytes.compare(end - tail.size(), tail.size(), tail) == 0;
  };
  if (format == "png") return bytes.size() > 8 && bytes.compare(1, 3, "PNG") == 0 && bytes.size() >= 12 && bytes.compare(bytes.size() - 8, 4, "IEND") == 0;
  if (format == "pdf") return bytes.compare(0, 5, "%PDF-") == 0 && ends_with("%%EOF");
  return bytes.find("<svg") != std::string::npos && ends_with("</svg>");
}

// cairo stamps a PDF with the time it was made: a fixed one, digit for digit (the offsets of the
// file's cross-reference table stay right), so that the same run gives the same file
void FixPdfDates(std::string* pdf) {
  for (const char* key : {"/CreationDate (D:", "/ModDate (D:"}) {
    size_t at = pdf->find(key);
    if (at == std::string::npos) continue;
    at += std::strlen(key);
    const char fixed[] = "20000101000000";
    for (size_t i = 0; i < 14 && at + i < pdf->size() && std::isdigit(static_cast<unsigned char>((*pdf)[at + i])); ++i) {
      (*pdf)[at + i] = fixed[i];
    }
  }
}

// a private directory for gnuplot's files, removed with everything in it
struct ScratchDirectory {
  std::string path;
  ScratchDirectory() {
    path = (std::filesystem::temp_directory_path() / "flotilla-figures-XXXXXX").string();
    if (!mkdtemp(path.data())) throw FigureError(std::string("cannot make a temporary directory for the figures: ") + std::strerror(errno));
  }
  ~ScratchDirectory() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

void DrawAll(const std::vector<Script>& scripts, const std::string& gnuplot, std::vector<FigureJob>* jobs) {
  const double timeout = GnuplotTimeout();
  ScratchDirectory scratch;
  // gnuplot takes some 40 ms to start: one process per core, each drawing its share in turn
  const size_t cores = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::vector<size_t>> batches(std::min(cores, jobs->size()));
  std::vector<double> load(batches.size(), 0);
  std::vector<std::vector<std::string>> paths(jobs->size());
  for (size_t i = 0; i < jobs->size(); ++i) {
    const size_t b = static_cast<size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    batches[b].push_back(i);
    load[b] += (*jobs)[i].name == "inputs" ? 2 : 1;  // two panels
    for (const std::string& format : (*jobs)[i].formats) paths[i].push_back(scratch.path + "/" + (*jobs)[i].name + "." + format);
  }
  std::vector<std::unique_ptr<Process>> processes;
  std::string failure;
  const Clock::time_point deadline = Deadline(timeout);  // for all of them together
  try {
    for (const std::vector<size_t>& batch : batches) {
      std::string text;
      for (size_t i : batch) text += FullScript(scripts[i], i, (*jobs)[i].formats, paths[i]);
      processes.push_back(std::make_unique<Process>());
      Start(gnuplot, text, processes.back().get());
    }
  } catch (const FigureError& e) {
    failure = e.what();
  }
  for (size_t b = 0; b < processes.size(); ++b) {
    if (processes[b]->pid < 0) continue;
    std::string names;
    for (size_t i : batches[b]) names += (names.empty() ? "" : ", ") + (*jobs)[i].name;
    std::string problem = Finish(processes[b].get(), names, jobs, deadline, timeout);
    for (size_t i : batches[b]) {
      FigureJob& job = (*jobs)[i];
      for (size_t f = 0; f < job.formats.size() && problem.empty(); ++f) {
        try {
          job.bytes[job.formats[f]] = ReadFile(paths[i][f]);
        } catch (const FigureError& e) {
          problem = std::string("gnuplot wrote no ") + job.name + "." + job.formats[f] + ": " + e.what();
        }
        if (problem.empty() && !Whole(job.formats[f], job.bytes[job.formats[f]])) {
          problem = "gnuplot's " + job.name + "." + job.formats[f] + " is incomplete (is " + scratch.path + " full?)";
        }
        if (problem.empty() && job.formats[f] == "pdf") FixPdfDates(&job.bytes["pdf"]);
      }
    }
    if (failure.empty()) failure = problem;
  }
  if (!failure.empty()) throw FigureError(failure);
}

bool Executable(const std::string& path) {
  struct stat st{};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

}  // namespace

std::vector<std::string> ParseFigureFormats(const std::string& list) {
  if (!list.empty() && list.back() == ',') throw FigureError("--figures: '" + list + "' ends with a comma");
  std::vector<std::string> formats;
  std::stringstream in(list);
  std::string f;
  while (std::getline(in, f, ',')) {
    const bool known = f == "png" || f == "svg" || f == "pdf";
    if (!known) throw FigureError("--figures: '" + f + "' is not a figure format (png, svg, pdf)");
    if (std::find(formats.begin(), formats.end(), f) != formats.end()) throw FigureError("--figures: '" + f + "' is given twice");
    formats.push_back(f);
  }
  if (formats.empty()) throw FigureError("--figures: no format given (png, svg, pdf)");
  return formats;
}

std::vector<std::string> RunFigureNames(const RunRecord& run) {
  std::vector<std::string> names = {"trajectories"};
  if (Followers(run).empty()) {  // a hand-made summary: a run always has followers
    if (run.maneuvering) names.push_back("shape_error");
    return names;
  }
  for (const char* n : {"errors", "errors_log", "inputs", "sway"}) names.push_back(n);
  if (run.gamma) names.push_back("gamma");
  if (run.maneuvering) names.push_back("shape_error");
  if (run.actuated) names.push_back("saturation");
  if (std::any_of(run.separation.begin(), run.separation.end(), [](double d) { return std::isfinite(d); })) names.push_back("separation");
  return names;
}

std::vector<std::string> AllFigureFileNames() {
  std::vector<std::string> files;
  for (const char* name : kRunFigures) {
    for (const char* f : kFormats) files.push_back(std::string(name) + "." + f);
  }
  return files;
}

std::vector<std::string> ComparisonFigureNames() { return {"comparison_errors", "comparison_errors_log"}; }

std::string FindGnuplot() {
  GnuplotTimeout();  // a bad limit is refused before a run, not after it
  std::string path;
  if (const char* given = std::getenv("FLOTILLA_GNUPLOT"); given && *given) {
    path = given;
    if (!Executable(path)) throw FigureError("cannot make figures: FLOTILLA_GNUPLOT=" + path + " is not an executable file");
  } else {
    const char* search = std::getenv("PATH");
    std::stringstream dirs(search ? search : "/usr/bin:/bin");
    std::string dir;
    while (path.empty() && std::getline(dirs, dir, ':')) {
      if (!dir.empty() && Executable(dir + "/gnuplot")) path = dir + "/gnuplot";
    }
    if (path.empty()) {
      throw FigureError("cannot make figures: gnuplot is not installed (Debian's gnuplot-nox; scripts/setup installs it), "
                        "or set FLOTILLA_GNUPLOT; --no-plots runs without figures");
    }
  }
  return path;
}

std::string GnuplotProblem(const std::string& gnuplot) {
  Process p;
  std::vector<FigureJob> none;
  try {
    Start(gnuplot, "set terminal pngcairo\nset terminal pdfcairo\nset terminal svg\n", &p);
  } catch (const FigureError& e) {
    return std::string("cannot make figures: ") + e.what();
  }
  const double timeout = std::min(GnuplotTimeout(), 20.0);  // a test of 40 ms
  const std::string problem = Finish(&p, "(a test of its terminals)", &none, Deadline(timeout), timeout);
  if (problem.empty()) return "";
  if (problem.find("did not finish") != std::string::npos) {
    char limit[32];
    std::snprintf(limit, sizeof(limit), "%g", timeout);
    return "cannot make figures: " + gnuplot + " did not answer a test of its terminals within " + limit + " s; it was stopped";
  }
  return "cannot make figures: " + gnuplot + " does not draw PNG, PDF and SVG through cairo (pngcairo, pdfcairo, svg: "
         "Debian's gnuplot-nox has them; --no-plots runs without figures): " + problem;
}

RunRecord ReadRun(const std::string& csv_path, const nlohmann::json& summary, const std::string& label) {
  RunRecord run;
  run.label = label;
  for (char& c : run.label) {
    if (static_cast<unsigned char>(c) < 0x20) c = '?';  // a legend is one line
  }
  try {
    run.law = summary.at("law").get<std::string>();
    if (label.find(run.law) == std::string::npos) run.label += " (" + run.law + ")";  // else it says so
    for (const auto& a : summary.at("agents")) {
      run.names.push_back(a.at("name").get<std::string>());
      for (char c : run.names.back()) {
        if (static_cast<unsigned char>(c) < 0x20) throw FigureError("summary of " + csv_path + ": an agent's name holds a control character");
      }
      run.leader.push_back(a.at("role").get<std::string>() == "leader");
      if (run.thresholds.empty() && a.contains("settle_times")) {
        for (const auto& [key, value] : a.at("settle_times").items()) {
          double th = 0;
          if (ParseNumber(key, &th)) run.thresholds.push_back(th);
        }
      }
    }
    if (summary.contains("triangles")) {
      for (const auto& tri : summary.at("triangles")) {
        std::vector<int> t = tri.get<std::vector<int>>();
        for (int a : t) {
          if (t.size() != 3 || a < 0 || static_cast<size_t>(a) >= run.names.size()) {
            throw FigureError("summary of " + csv_path + ": triangle " + tri.dump() + " names no agent of its " +
                              std::to_string(run.names.size()) + " (a triangle is three indices into \"agents\", 0 ... " +
                              std::to_string(run.names.size() - 1) + ")");
          }
        }
        run.triangles.push_back(t);
      }
    }
    if (summary.contains("safety") && summary.at("safety").contains("obstacle_outlines")) {
      for (const auto& o : summary.at("safety").at("obstacle_outlines")) {
        std::vector<std::pair<double, double>> outline;
        for (const auto& q : o.at("outline")) {
          const double x = q.at(0).get<double>(), y = q.at(1).get<double>();
          if (!std::isfinite(x) || !std::isfinite(y)) throw FigureError("summary of " + csv_path + ": an obstacle's outline is not finite");
          outline.emplace_back(x, y);
        }
        if (outline.size() < 3 || outline.size() > 10000) {
          throw FigureError("summary of " + csv_path + ": an obstacle's outline has " + std::to_string(outline.size()) +
                            " points (3 to 10000)");
        }
        run.obstacles.push_back(std::move(outline));
      }
    }
    run.maneuvering = summary.value("maneuvering", false);
    run.duration = summary.value("duration", 0.0);
    run.sample_period = summary.value("sample_period", 0.0);
    run.actuated = summary.contains("actuators");
    if (summary.contains("safety")) run.safety_distance = summary.at("safety").value("safety_distance", 0.0);
    if (!std::isfinite(run.safety_distance) || run.safety_distance < 0) {
      throw FigureError("summary of " + csv_path + ": safety_distance " + Num(run.safety_distance) + " is not a distance");
    }
  } catch (const nlohmann::json::exception& e) {
    throw FigureError("summary of " + csv_path + ": not a run's summary (" + e.what() + ")");
  }
  if (run.names.empty()) throw FigureError("summary of " + csv_path + ": no agents");
  if (run.thresholds.empty()) run.thresholds = {0.1, 0.01};
  std::sort(run.thresholds.begin(), run.thresholds.end(), std::greater<double>());

  {
    // the header first: a file that is no trajectory is refused before it is read whole
    std::ifstream head(csv_path, std::ios::binary);
    char first[2] = {0, 0};
    head.read(first, 2);
    if (head.gcount() < 2 || first[0] != 't' || first[1] != ',') {
      throw FigureError(csv_path + ": not a run's trajectory (its first line is not the header t,agent,role,...)");
    }
  }
  const std::string text = ReadFile(csv_path);
  size_t at = 0;
  std::vector<std::string> fields;
  if (!NextRecord(text, &at, &fields) || fields.empty() || fields[0] != "t") {
    throw FigureError(csv_path + ": not a run's trajectory (its first line is not the header t,agent,role,...)");
  }
  std::map<std::string, size_t> column;
  for (size_t i = 0; i < fields.size(); ++i) column[fields[i]] = i;
  const char* required[] = {"t", "agent", "x", "y", "v", "hx", "hy", "error", "F", "T", "shape_error", "gamma"};
  for (const char* c : required) {
    if (!column.count(c)) throw FigureError(csv_path + ": not a run's trajectory (no column '" + std::string(c) + "')");
  }
  const bool saturation_columns = column.count("F_saturated") && column.count("T_saturated");
  run.actuated = run.actuated && saturation_columns;

  const size_t n = run.names.size();
  // rows are whole samples of n agents in the summary's order; a cut-off end is dropped
  const size_t lines = static_cast<size_t>(std::count(text.begin() + static_cast<long>(at), text.end(), '\n'));
  const size_t stride = std::max<size_t>(1, (lines / n + kMaxSamples - 1) / kMaxSamples);
  size_t line = 1, sample = 0;
  std::vector<double> pending(11 * n), last(11 * n);  // the sample being read, the last whole one: 11 numbers per agent
  double t_pending = 0, t_last = 0;
  // per sample: the shape error, the footprints' separation and obstacle clearance (NaN: not known)
  using Frame = std::array<double, 3>;
  Frame frame_pending{}, frame_last{};
  const bool separation_columns = column.count("separation") && column.count("clearance");
  double gamma_min = INFINITY, gamma_max = -INFINITY;
  auto keep = [&](const std::vector<double>& values, double t, const Frame& frame) {
    run.t.push_back(t);
    run.shape_error.push_back(frame[0]);
    run.separation.push_back(frame[1]);
    run.clearance.push_back(frame[2]);
    std::vector<double>* out[11] = {&run.x, &run.y, &run.hx, &run.hy, &run.error, &run.F, &run.T, &run.v, &run.gamma_value,
                                    &run.F_saturated, &run.T_saturated};
    for (size_t a = 0; a < n; ++a) {
      for (int i = 0; i < 11; ++i) out[i]->push_back(values[11 * a + static_cast<size_t>(i)]);
    }
  };
  size_t agent = 0, last_whole_line = 1;
  bool whole = true, kept_last = false;
  std::string cut;
  while (at < text.size()) {
    if (!NextRecord(text, &at, &fields)) {
      whole = false;
      cut = "its last line is cut off";
      break;
    }
    ++line;
    if (fields.size() != column.size()) {
      throw FigureError(csv_path + ": line " + std::to_string(line) + " has " + std::to_string(fields.size()) + " fields, not " +
                        std::to_string(column.size()));
    }
    if (fields[column["agent"]] != run.names[agent]) {
      throw FigureError(csv_path + ": line " + std::to_string(line) + " is agent '" + fields[column["agent"]] + "' where the summary has '" +
                        run.names[agent] + "': the files are not of one run");
    }
    double t = 0;
    double* p = pending.data() + 11 * agent;
    const char* names[9] = {"x", "y", "hx", "hy", "error", "F", "T", "v", "t"};
    for (int i = 0; i < 9; ++i) {
      const std::string& field = fields[column[names[i]]];
      double* value = i < 8 ? p + i : &t;
      if (!ParseNumber(field, value) || !std::isfinite(*value)) {
        throw FigureError(csv_path + ": line " + std::to_string(line) + ": " + names[i] + " is '" + field + "', not a finite number");
      }
    }
    const std::string& g = fields[column["gamma"]];
    p[8] = NAN;
    if (!g.empty() && !ParseNumber(g, p + 8)) throw FigureError(csv_path + ": line " + std::to_string(line) + ": gamma is not a number");
    if (!run.leader[agent] && std::isfinite(p[8])) {
      gamma_min = std::min(gamma_min, p[8]);
      gamma_max = std::max(gamma_max, p[8]);
    }
    p[9] = saturation_columns && fields[column["F_saturated"]] == "1" ? 1 : 0;
    p[10] = saturation_columns && fields[column["T_saturated"]] == "1" ? 1 : 0;
    if (agent == 0) {
      t_pending = t;
      if (!ParseNumber(fields[column["shape_error"]], &frame_pending[0])) {
        throw FigureError(csv_path + ": line " + std::to_string(line) + ": shape_error is not a number");
      }
      for (int i = 0; i < 2; ++i) {
        const char* name = i == 0 ? "separation" : "clearance";
        double& value = frame_pending[static_cast<size_t>(i) + 1];
        value = NAN;
        const std::string field = separation_columns ? fields[column[name]] : "";
        if (!field.empty() && (!ParseNumber(field, &value) || !std::isfinite(value))) {
          throw FigureError(csv_path + ": line " + std::to_string(line) + ": " + name + " is '" + field + "', not a finite number");
        }
      }
    } else if (t != t_pending) {
      throw FigureError(csv_path + ": line " + std::to_string(line) + " is at t = " + fields[column["t"]] +
                        " within the sample at t = " + Num(t_pending));
    }
    if (++agent == n) {
      agent = 0;
      kept_last = sample % stride == 0;
      if (kept_last) keep(pending, t_pending, frame_pending);
      last.swap(pending);
      t_last = t_pending;
      frame_last = frame_pending;
      ++sample;
      last_whole_line = line;
    }
  }
  if (agent != 0) {
    whole = false;
    cut = cut.empty() ? "its last sample has " + std::to_string(agent) + " of " + std::to_string(n) + " agents"
                      : cut + ", and its last sample is incomplete";
  }
  if (sample > 0 && !kept_last) keep(last, t_last, frame_last);  // the last whole sample is always drawn
  if (run.t.empty()) throw FigureError(csv_path + ": no whole sample to plot");
  // cut at a line break between two samples: the samples end before the run did
  if (whole && run.duration > 0 && t_last < run.duration - 0.5 * std::max(run.sample_period, 1e-9)) {
    whole = false;
    cut = "its samples end at t = " + Num(t_last) + " s, and its summary's run at " + Num(run.duration) + " s";
  }
  if (!whole) {
    run.truncation = csv_path + " is truncated (" + cut + "): the figures show its " + std::to_string(sample) +
                     " whole samples, up to t = " + Num(t_last) + " s (line " + std::to_string(last_whole_line) + ")";
  }
  run.gamma = gamma_max > gamma_min;
  return run;
}

RunRecord ReadRunDirectory(const std::string& dir, const std::string& label_given) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw FigureError(dir + (fs::exists(fs::symlink_status(dir, ec)) ? ": not a directory" : ": no such directory"));
  const std::string csv = (fs::path(dir) / "trajectory.csv").string(), summary = (fs::path(dir) / "summary.json").string();
  for (const std::string& f : {csv, summary}) {
    struct stat st;
    if (stat(f.c_str(), &st) != 0) {
      throw FigureError(dir + " is not a finished run's directory: it has no " + fs::path(f).filename().string());
    }
    if (!S_ISREG(st.st_mode)) {  // a FIFO would block the read, a device read for ever
      const char* kind = S_ISFIFO(st.st_mode) ? "a FIFO" : S_ISCHR(st.st_mode) ? "a character device" : S_ISBLK(st.st_mode) ? "a block device"
                         : S_ISDIR(st.st_mode) ? "a directory" : S_ISSOCK(st.st_mode) ? "a socket" : "not a regular file";
      throw FigureError(f + " is " + std::string(kind) + " (or a link to one), not a run's file: plot reads only regular files");
    }
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(summary));
  } catch (const nlohmann::json::exception& e) {
    throw FigureError(summary + ": not JSON (" + e.what() + ")");
  }
  std::string label = label_given.empty() ? fs::path(dir).lexically_normal().filename().string() : label_given;
  if (label.empty() || label == ".") label = fs::weakly_canonical(dir, ec).filename().string();
  return ReadRun(csv, j, label);
}

void DrawRunFigures(const RunRecord& run, const std::string& gnuplot, std::vector<FigureJob>* jobs) {
  std::vector<Script> scripts;
  for (const FigureJob& job : *jobs) scripts.push_back(RunScript(run, job.name));
  DrawAll(scripts, gnuplot, jobs);
}

void DrawComparisonFigures(const std::vector<RunRecord>& runs, const std::string& gnuplot, std::vector<FigureJob>* jobs) {
  std::vector<Script> scripts;
  for (const FigureJob& job : *jobs) scripts.push_back(ComparisonScript(runs, job.name == "comparison_errors_log"));
  DrawAll(scripts, gnuplot, jobs);
}

}  // namespace flotilla
