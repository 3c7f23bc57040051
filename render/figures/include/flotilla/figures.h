// A finished run's figures, for papers: drawn by gnuplot (Debian's gnuplot-nox, its cairo
// terminals) from the run's own files, trajectory.csv and summary.json, so that `flotilla run`
// and `flotilla plot DIR` draw the same figures from the same bytes. No MuJoCo, no OpenGL: each
// figure is a gnuplot process of its own, started after the simulation, all in parallel.
#ifndef FLOTILLA_FIGURES_H_
#define FLOTILLA_FIGURES_H_

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flotilla {

// what is wrong with a run directory, a format list or gnuplot; the message names the file
class FigureError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run as its files hold it: the whole samples of trajectory.csv, evenly thinned to some 1,000
// with the last kept (what a figure draws; a cut-off end is dropped and said in `truncation`),
// and what the figures need from summary.json.
struct RunRecord {
  std::string label;  // for legends: the directory's name and the law
  std::string law;
  std::vector<std::string> names;
  std::vector<bool> leader;
  std::vector<std::vector<int>> triangles;  // agent indices
  std::vector<std::vector<std::pair<double, double>>> obstacles;  // outlines (summary.json's safety)
  std::vector<double> thresholds;           // the settling thresholds, in m
  bool maneuvering = false, actuated = false, gamma = false;
  std::vector<double> t;  // sample times
  // per sample k and agent a at [k * n + a]
  std::vector<double> x, y, hx, hy, error, F, T, v, gamma_value, F_saturated, T_saturated;
  std::vector<double> shape_error;  // per sample
  std::vector<double> separation, clearance;  // per sample: the closest footprints (NaN: not in the CSV)
  double safety_distance = 0;                 // the summary's
  double duration = 0, sample_period = 0;  // the summary's
  std::string truncation;          // "" when the CSV is whole

  size_t agents() const { return names.size(); }
  size_t samples() const { return t.size(); }
};

// Reads DIR/trajectory.csv and DIR/summary.json; throws FigureError naming the file when DIR is
// not a run's directory or a file is not what a run writes.
// `label`: for legends, instead of the directory's name.
RunRecord ReadRunDirectory(const std::string& dir, const std::string& label = "");
// The same from a CSV file and the summary as a run has it in memory (`flotilla run`).
RunRecord ReadRun(const std::string& csv_path, const nlohmann::json& summary, const std::string& label);

// "png", "png,svg,pdf", ...: each once, from png, svg, pdf; throws FigureError on another
std::vector<std::string> ParseFigureFormats(const std::string& list);

// The figures a run gets, by base name: trajectories, errors, errors_log, inputs, sway, and
// gamma (adaptive laws), shape_error (maneuvering leaders), saturation (actuator models),
// separation (a CSV with the separation columns).
std::vector<std::string> RunFigureNames(const RunRecord& run);
// Every file name a run's figures may take (so that an earlier run's are removed).
std::vector<std::string> AllFigureFileNames();
// The figures comparing runs: comparison_errors, comparison_errors_log.
std::vector<std::string> ComparisonFigureNames();

// gnuplot's path (FLOTILLA_GNUPLOT, else gnuplot on PATH); throws FigureError when there is none
std::string FindGnuplot();
// "" when that gnuplot starts and has the terminals the figures use (some 40 ms), else why not
std::string GnuplotProblem(const std::string& gnuplot);

// What gnuplot reported of a drawn figure: its canvas and the plot area in terminal units, and
// the axes' ranges (the trajectory figure's scales are equal when px per m agree).
struct FigureAxes {
  double term_x_min = 0, term_x_max = 0, term_y_min = 0, term_y_max = 0;
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  double x_per_unit() const { return (term_x_max - term_x_min) / (x_max - x_min); }
  double y_per_unit() const { return (term_y_max - term_y_min) / (y_max - y_min); }
};

// One figure to draw: its base name and formats; Draw* fill in its files' bytes (gnuplot writes
// them into a private temporary directory, checked whole) and what gnuplot reported.
struct FigureJob {
  std::string name;
  std::vector<std::string> formats;
  std::map<std::string, std::string> bytes;  // format -> the file's contents
  FigureAxes axes;                           // of the first format's drawing
};

// Draws each job's figure of the run in every format, in parallel; throws FigureError with
// gnuplot's message when one fails.
void DrawRunFigures(const RunRecord& run, const std::string& gnuplot, std::vector<FigureJob>* jobs);
// The error curves of several runs on one figure (linear and logarithmic), a legend per run.
void DrawComparisonFigures(const std::vector<RunRecord>& runs, const std::string& gnuplot, std::vector<FigureJob>* jobs);

}  // namespace flotilla

#endif  // FLOTILLA_FIGURES_H_
