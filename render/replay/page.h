// What the two pages share (internal to flotilla_replay): their bundled templates
// (build/web/pages.cc, made by web/build.mjs), writing one with its data where the template says
// <!--FLOTILLA_PAYLOAD-->, and reading an input file of a run or a study.
#ifndef FLOTILLA_REPLAY_PAGE_H_
#define FLOTILLA_REPLAY_PAGE_H_

#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "flotilla/output_file.h"

namespace flotilla::pages {

enum class Page { kReplay, kReport };

// Writes `page`'s template into an OutputFile for `path` with `meta` as its JSON header and
// `payload` as base64 chunks (each whole groups of three bytes, so each decodes alone); closed,
// not committed. Throws OutputError.
std::unique_ptr<OutputFile> Write(const std::string& path, Page page, const nlohmann::json& meta, std::string_view payload = {});

// The file's bytes when it is a regular file (never a FIFO, which would block, or a device);
// throws ReplayError naming it, with `missing` when it is not there.
std::string ReadRegularFile(const std::string& path, const std::string& missing);

}  // namespace flotilla::pages

#endif  // FLOTILLA_REPLAY_PAGE_H_
