#include "test_support.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

namespace flotilla::testing {

std::string SourceDir() { return FLOTILLA_SOURCE_DIR; }

std::string Sci(double x) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6e", x);
  return text;
}

namespace {

// "$MODELS" as a scene in scenes/ finds models/
std::string WithModels(std::string text) {
  for (size_t at = text.find("$MODELS"); at != std::string::npos; at = text.find("$MODELS")) text.replace(at, 7, "../models");
  return text;
}

}  // namespace

Scene LoadSceneXml(const std::string& xml) {
  return Scene::LoadFromString(WithModels(xml), SourceDir() + "/scenes/from_string.xml");
}

std::string WriteTempXml(const std::string& xml) {
  static std::atomic<int> counter{0};
  // MuJoCo resolves includes relative to the model file: give the temp dir a link to models/
  // per source tree too: a stale dir of a reused pid may link another tree's models/
  const auto dir = std::filesystem::temp_directory_path() /
                   ("flotilla_test_" + std::to_string(getpid()) + "_" +
                    std::to_string(std::hash<std::string>{}(SourceDir()) % 1000000));
  std::filesystem::create_directories(dir / "scenes");
  std::error_code ignored;
  std::filesystem::create_directory_symlink(SourceDir() + "/models", dir / "models", ignored);
  const auto path = dir / "scenes" / ("model_" + std::to_string(counter++) + ".xml");  // like the shipped scenes
  { std::ofstream(path) << WithModels(xml); }
  return path.string();
}

ModelPtr LoadXml(const std::string& xml, std::string* error) {
  const std::string path = WriteTempXml(xml);
  char message[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, message, sizeof(message));
  std::filesystem::remove(path);
  if (!m && error) *error = message;
  return ModelPtr(m);
}

std::string ShippedSceneWith(const std::string& scene, const std::string& from, const std::string& to) {
  std::ifstream in(SourceDir() + "/scenes/" + scene);
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const size_t at = xml.find(from);
  if (at == std::string::npos) throw std::runtime_error("'" + from + "' not in " + scene);
  return xml.replace(at, from.size(), to);
}

std::string VesselBody(const std::string& name, const std::string& type, double x, double y,
                       double yaw_deg) {
  std::ostringstream out;
  out << "<body name=\"" << name << "\" pos=\"" << x << " " << y << " 0\" euler=\"0 0 " << yaw_deg
      << "\" childclass=\"" << type << "\">"
      << "<joint class=\"vessel_x\"/><joint class=\"vessel_y\"/><joint class=\"vessel_yaw\"/>"
      << "<geom/><site name=\"" << name << "\"/></body>\n";
  return out.str();
}

std::string VesselMotors(const std::string& name) {
  return "<motor name=\"" + name + "/F\" site=\"" + name + "\" class=\"vessel_surge_force\"/>" +
         "<motor name=\"" + name + "/T\" site=\"" + name + "\" class=\"vessel_yaw_moment\"/>\n";
}

std::string SceneXml(const std::string& bodies, const std::string& motors,
                     const std::string& custom) {
  return "<mujoco><include file=\"$MODELS/common.xml\"/>"
         "<include file=\"$MODELS/paper_usv.xml\"/><include file=\"$MODELS/monohull_ship.xml\"/>"
         "<include file=\"$MODELS/cybership2.xml\"/>"
         "<worldbody>" + bodies + "</worldbody><actuator>" + motors + "</actuator>" +
         (custom.empty() ? "" : "<custom>" + custom + "</custom>") + "</mujoco>";
}

ShellResult RunShell(const std::string& command) {
  ShellResult result;
  FILE* pipe = popen((command + " 2>&1 < /dev/null").c_str(), "r");
  if (!pipe) return result;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) result.out.append(buffer, n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string PaperDisturbance(const std::string& name) {
  return "<numeric name=\"" + name + "/w_u\" data=\"50 30 2 0 30 10 0\"/>"
         "<numeric name=\"" + name + "/w_r\" data=\"100 60 2 0 40 10 0\"/>";
}

std::string MakeTempDir(const std::string& name) {
  std::string pattern = ::testing::TempDir() + "/" + name + "_XXXXXX";
  if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp " + pattern + " failed");
  return pattern;
}

std::string MissingNodePackage(const std::string& package) {
  return std::filesystem::exists(SourceDir() + "/web/node_modules/" + package + "/package.json")
             ? ""
             : "web/node_modules has no " + package + " (scripts/setup runs npm ci in web/)";
}

std::string MissingBrowser() {
  const char* given = std::getenv("FLOTILLA_CHROMIUM");
  const std::string chromium = given && *given ? given : "/usr/bin/chromium";
  if (access(chromium.c_str(), X_OK) != 0) return chromium + " is not there (Debian's chromium; scripts/test installs it)";
  return MissingNodePackage("puppeteer-core");
}

std::string MissingSphinx() {
  return RunShell("/usr/bin/python3 -c 'import sphinx, myst_parser'").exit_code == 0
             ? ""
             : "Debian's python3-sphinx and python3-myst-parser are not installed (scripts/test and scripts/docs install them)";
}

}  // namespace flotilla::testing
