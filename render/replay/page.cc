#include "page.h"

#include <sys/stat.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "flotilla/replay.h"

namespace flotilla {
namespace web {
extern const unsigned char kReplayPage[], kReportPage[];
extern const std::size_t kReplayPageSize, kReportPageSize;
}  // namespace web

namespace pages {
namespace {

constexpr const char* kPayload = "<!--FLOTILLA_PAYLOAD-->";
constexpr size_t kChunk = 3 << 21;  // bytes per base64 chunk: whole groups of three

void Base64(std::string_view in, std::string* out) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  out->clear();
  out->reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= in.size(); i += 3) {
    const uint32_t v = (uint32_t(uint8_t(in[i])) << 16) | (uint32_t(uint8_t(in[i + 1])) << 8) | uint8_t(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out->push_back(kDigits[(v >> s) & 63]);
  }
  if (i < in.size()) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
    out->push_back(kDigits[(v >> 18) & 63]);
    out->push_back(kDigits[(v >> 12) & 63]);
    out->push_back(i + 1 < in.size() ? kDigits[(v >> 6) & 63] : '=');
    out->push_back('=');
  }
}

// JSON inside a <script>: every '<' escaped, so that nothing in it (a name, a path) ends the element
std::string ScriptJson(const nlohmann::json& j) {
  const std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

std::unique_ptr<OutputFile> Write(const std::string& path, Page page, const nlohmann::json& meta, std::string_view payload) {
  const std::string_view text =
      page == Page::kReplay ? std::string_view(reinterpret_cast<const char*>(web::kReplayPage), web::kReplayPageSize)
                            : std::string_view(reinterpret_cast<const char*>(web::kReportPage), web::kReportPageSize);
  const size_t at = text.find(kPayload);
  if (at == std::string_view::npos) throw std::logic_error("a page's template has no payload marker");
  auto file = std::make_unique<OutputFile>(path);
  file->Write(text.substr(0, at));
  file->Write("<script id=\"flotilla-meta\" type=\"application/json\">" + ScriptJson(meta) + "</script>\n");
  std::string chunk;
  for (size_t from = 0; from < payload.size(); from += kChunk) {
    Base64(payload.substr(from, kChunk), &chunk);
    file->Write("<script class=\"flotilla-data\" type=\"application/octet-stream\">");
    file->Write(chunk);
    file->Write("</script>\n");
  }
  file->Write(text.substr(at + std::strlen(kPayload)));
  file->Close();
  return file;
}

std::string ReadRegularFile(const std::string& path, const std::string& missing) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) throw ReplayError(missing);
  if (!S_ISREG(st.st_mode)) throw ReplayError(path + " is not a regular file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw ReplayError(path + ": cannot read it");
  return text.str();
}

}  // namespace pages
}  // namespace flotilla
