// report.html: a finished study as one self-contained page (web/src/report, bundled at build
// time): its settings (study.json), its results table (results.csv, embedded as it is), each
// metric against its parameters, the convergence rate, and links to its saved runs' replays.
#ifndef FLOTILLA_REPORT_H_
#define FLOTILLA_REPORT_H_

#include <memory>
#include <string>

#include "flotilla/output_file.h"

namespace flotilla {

// Writes DIR/report.html from DIR/study.json and DIR/results.csv (and links DIR/runs/<i>/replay.html
// where a saved run has one), closed, not committed. Throws ReplayError naming a file that is
// missing or not what a study writes; OutputError on a write.
std::unique_ptr<OutputFile> WriteStudyReport(const std::string& dir);

}  // namespace flotilla

#endif  // FLOTILLA_REPORT_H_
