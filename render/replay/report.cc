#include "flotilla/report.h"

#include <sys/stat.h>

#include <sstream>

#include <nlohmann/json.hpp>

#include "flotilla/replay.h"
#include "page.h"

namespace flotilla {

std::unique_ptr<OutputFile> WriteStudyReport(const std::string& dir) {
  nlohmann::json study;
  const std::string study_path = dir + "/study.json", results_path = dir + "/results.csv";
  try {
    study = nlohmann::json::parse(pages::ReadRegularFile(study_path, study_path + ": not there (a study writes it when all its runs are done)"));
  } catch (const nlohmann::json::exception& e) {
    throw ReplayError(study_path + ": not JSON (" + e.what() + ")");
  }
  const std::string results = pages::ReadRegularFile(results_path, results_path + ": not there (a study writes it when all its runs are done)");
  if (results.rfind("index,", 0) != 0) throw ReplayError(results_path + ": not a study's results (its header does not begin with index,)");
  if (results.back() != '\n') throw ReplayError(results_path + ": its last line is cut off: the file is truncated");
  // the saved runs' replays, by run index (the first column)
  nlohmann::json replays = nlohmann::json::object();
  long rows = -1;
  std::stringstream lines(results);
  for (std::string line; std::getline(lines, line); ++rows) {
    if (rows < 0) continue;
    const std::string index = line.substr(0, line.find(','));
    const std::string page = "runs/" + index + "/replay.html";
    struct stat st;
    if (lstat((dir + "/" + page).c_str(), &st) == 0 && S_ISREG(st.st_mode)) replays[index] = page;
  }
  if (study.contains("runs") && study["runs"].is_number() && study["runs"].get<long>() != rows) {
    throw ReplayError(results_path + ": " + std::to_string(rows) + " runs, where study.json says " + study["runs"].dump() +
                      ": the files are not of one finished study");
  }
  nlohmann::json meta = {{"format", "flotilla-report"}, {"version", 1}, {"title", study.value("study_file", dir)},
                         {"study", study}, {"results_csv", results}, {"replays", replays}};
  return pages::Write(dir + "/report.html", pages::Page::kReport, meta);
}

}  // namespace flotilla
