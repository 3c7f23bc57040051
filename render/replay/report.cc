#include "flotilla/report.h"

#include <sys/stat.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "flotilla/replay.h"

namespace flotilla {
namespace web {
extern const unsigned char kReportPage[];
extern const std::size_t kReportPageSize;
}  // namespace web

namespace {

// a study's file, read only when it is a regular file (not a FIFO that would block, not a link)
std::string ReadStudyFile(const std::string& path) {
  struct stat st;
  if (lstat(path.c_str(), &st) != 0) throw ReplayError(path + ": not there (a study writes it when all its runs are done)");
  if (!S_ISREG(st.st_mode)) throw ReplayError(path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw ReplayError(path + ": cannot read it");
  return text.str();
}

}  // namespace

std::unique_ptr<OutputFile> WriteStudyReport(const std::string& dir) {
  nlohmann::json study;
  const std::string study_path = dir + "/study.json", results_path = dir + "/results.csv";
  try {
    study = nlohmann::json::parse(ReadStudyFile(study_path));
  } catch (const nlohmann::json::exception& e) {
    throw ReplayError(study_path + ": not JSON (" + e.what() + ")");
  }
  const std::string results = ReadStudyFile(results_path);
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
  const std::string json = ScriptJson(meta);
  const std::string page(reinterpret_cast<const char*>(web::kReportPage), web::kReportPageSize);
  const size_t at = page.find("<!--FLOTILLA_PAYLOAD-->");
  if (at == std::string::npos) throw std::logic_error("the report template has no payload marker");
  auto file = std::make_unique<OutputFile>(dir + "/report.html");
  file->Write(std::string_view(page).substr(0, at));
  file->Write("<script id=\"flotilla-meta\" type=\"application/json\">" + json + "</script>\n");
  file->Write(std::string_view(page).substr(at + std::strlen("<!--FLOTILLA_PAYLOAD-->")));
  file->Close();
  return file;
}

}  // namespace flotilla
