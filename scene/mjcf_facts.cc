#include "mjcf_facts.h"

#include <strings.h>
#include <sys/stat.h>
#include <tinyxml2.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace flotilla::internal {
namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

// a file an asset element names, resolved once the whole model is read
struct AssetFile {
  std::string element, attribute, file;
  bool texture = false;  // under <compiler texturedir>, else meshdir
};

// the documents of a model: the main file and its includes, kept alive while we look
struct Model {
  // MuJoCo 2.2.2's directory of the main file: up to its last '/', or "" (includes and assets are
  // relative to it, and an include's "absolute" path is appended to it too)
  std::string directory;
  std::vector<std::unique_ptr<XMLDocument>> documents;
  std::map<std::string, const XMLElement*> classes;  // default class -> its <default>
  std::map<std::string, std::string> named_types;    // class -> a numeric naming its hull
  std::set<std::string> seen_hull;                   // bodies whose hull geom is found
  std::vector<AssetFile> assets;
  std::string meshdir, texturedir;  // <compiler>'s, the last given (MuJoCo reads each in turn)
  bool strippath = false;
  std::string include;  // the include being read ("" in the main file)
  std::vector<std::string> included;  // the paths opened as includes, in this pass
  MjcfFacts facts;
  int depth = 0;
};

int CountValues(const char* text) {
  std::istringstream in(text);
  int n = 0;
  for (std::string word; in >> word;) ++n;
  return n;
}

// the user values a geom gets from class `name` and the classes it inherits from, -1 when none
int FromClass(const Model& model, const std::string& name) {
  auto it = model.classes.find(name);
  if (it == model.classes.end()) return -1;
  for (const XMLElement* d = it->second; d && std::string(d->Name()) == "default";) {
    for (const XMLElement* g = d->FirstChildElement("geom"); g; g = g->NextSiblingElement("geom")) {
      if (const char* user = g->Attribute("user")) return CountValues(user);
    }
    const auto* parent = d->Parent() ? d->Parent()->ToElement() : nullptr;
    d = parent;
  }
  return -1;
}

// whether user="..." holds a nonzero value: MuJoCo pads with zeros, so all zeros is no data
bool HasNonzero(const char* text) {
  std::istringstream in(text);
  for (std::string word; in >> word;) {
    if (std::strtod(word.c_str(), nullptr) != 0) return true;
  }
  return false;
}

// the class of a <default>: "main" at the top, as MuJoCo names it
std::string ClassOf(const XMLElement* d) {
  const char* name = d->Attribute("class");
  const auto* parent = d->Parent() ? d->Parent()->ToElement() : nullptr;
  return name ? name : (parent && std::string(parent->Name()) == "default" ? "" : "main");
}

const char* ClassUser(const XMLElement* d) {
  const XMLElement* g = d->FirstChildElement("geom");
  return g ? g->Attribute("user") : nullptr;
}

// Where a geom's hull data comes from: its own user=, else the nearest class of its chain that
// either names a hull or sets user= (a nearer class overrides, as MuJoCo's defaults do). Returns
// the named type, "" for user data, nullopt when the geom has none.
std::optional<std::string> HullOf(const Model& model, const XMLElement* geom, const std::string& cls) {
  if (const char* user = geom->Attribute("user")) return HasNonzero(user) ? std::optional<std::string>("") : std::nullopt;
  auto it = model.classes.find(cls);
  if (it == model.classes.end()) return std::nullopt;
  for (const XMLElement* d = it->second; d && std::string(d->Name()) == "default";) {
    const std::string name = ClassOf(d);
    if (model.named_types.count(name)) return name;
    if (const char* user = ClassUser(d)) return HasNonzero(user) ? std::optional<std::string>("") : std::nullopt;
    d = d->Parent() ? d->Parent()->ToElement() : nullptr;
  }
  return std::nullopt;
}

// MuJoCo expands includes before it checks the schema, by a name compared without case
bool IsInclude(const std::string& tag) { return strcasecmp(tag.c_str(), "include") == 0; }

// a directory of <compiler> as MuJoCo 2.2.2 uses it: with a trailing '/'
std::string AsDirectory(std::string dir) {
  if (!dir.empty() && dir.back() != '/' && dir.back() != '\\') dir += '/';
  return dir;
}

bool IsAbsolute(const std::string& path) {
  return !path.empty() && (path[0] == '/' || path[0] == '\\' || path.find(":/") != std::string::npos ||
                           path.find(":\\") != std::string::npos);
}

// MuJoCo reads a file it opens whole: one larger than this is refused, as a scene file is
constexpr off_t kMaxFileBytes = off_t{512} << 20;

// what is wrong with the file at `path` that MuJoCo (or a library of its) would open, or ""
// (a missing file is MuJoCo's to report)
std::string FileProblem(const std::string& what, const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return "";
  const std::string where = what + " (opened as '" + path + "')";
  if (!S_ISREG(st.st_mode)) return where + ": is not a regular file";  // a FIFO blocks, a device reads for ever
  if (st.st_size > kMaxFileBytes) {
    return where + ": is " + std::to_string(st.st_size >> 20) + " MiB; a file a scene opens is at most 512 MiB";
  }
  return "";
}

// tinyobjloader's material libraries for an OBJ at `path`: each `mtllib` name, in each directory
// of its search path (the OBJ's directory, split at ':' as tinyobjloader splits it)
std::vector<std::string> MaterialLibraries(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string beside = path.substr(0, path.find_last_of('/') + 1);
  std::vector<std::string> dirs;
  if (!beside.empty()) {
    dirs.push_back(beside);
    std::stringstream parts(beside.substr(0, beside.size() - 1));
    for (std::string part; std::getline(parts, part, ':');) dirs.push_back(part + "/");
  } else {
    dirs.push_back("");
  }
  std::vector<std::string> files;
  std::string line;
  for (char c; in.get(c);) {
    if (c != '\n' && c != '\r') {
      if (line.size() < 4096) line += c;
      continue;
    }
    std::istringstream words(line);
    std::string word;
    if (words >> word && word == "mtllib") {
      while (words >> word) {
        for (const std::string& dir : dirs) files.push_back(dir + word);
      }
    }
    line.clear();
    if (files.size() > 1000) break;
  }
  std::istringstream words(line);  // a last line without its end
  std::string word;
  if (words >> word && word == "mtllib") {
    while (words >> word) {
      for (const std::string& dir : dirs) files.push_back(dir + word);
    }
  }
  return files;
}

// Every file MuJoCo will open for an asset, resolved as its compiler does (mjuu_makefullname), and
// the material libraries an OBJ mesh names (tinyobjloader opens them): the first problem found.
void CheckAssetFiles(Model* model) {
  for (const AssetFile& asset : model->assets) {
    if (!model->facts.bad_file.empty()) return;
    std::string file = asset.file;
    if (model->strippath) {
      const size_t slash = file.find_last_of("/\\");
      if (slash != std::string::npos) file = file.substr(slash + 1);
    }
    const std::string dir = AsDirectory(asset.texture ? model->texturedir : model->meshdir);
    const std::string path = IsAbsolute(file) ? file : IsAbsolute(dir) ? dir + file : model->directory + dir + file;
    const std::string what = asset.element + " " + asset.attribute + "='" + asset.file + "'";
    model->facts.bad_file = FileProblem(what, path);
    if (!model->facts.bad_file.empty()) return;
    // MuJoCo tells a mesh's format by the name's last three letters
    const bool obj = file.size() >= 3 && strcasecmp(file.c_str() + file.size() - 3, "obj") == 0;
    if (!obj || asset.element != "mesh") continue;
    for (const std::string& library : MaterialLibraries(path)) {
      model->facts.bad_file = FileProblem(what + "'s mtllib '" + library.substr(library.find_last_of('/') + 1) + "'", library);
      if (!model->facts.bad_file.empty()) return;
    }
  }
}

// the root of an included file, kept alive in model; null when it cannot be read
const XMLElement* Include(Model* model, const XMLElement* include) {
  const char* file = include->Attribute("file");
  if (!file || !model->facts.bad_file.empty()) return nullptr;
  const std::string path = model->directory + file;  // as MuJoCo 2.2.2's mjIncludeXML, even for "/..."
  // MuJoCo refuses a file included twice by its name (compared without case): it says so
  for (const std::string& seen : model->included) {
    if (strcasecmp(seen.c_str(), path.c_str()) == 0) return nullptr;
  }
  model->included.push_back(path);
  if (model->depth >= 200 || model->included.size() > 5000) {
    model->facts.bad_file = "include '" + std::string(file) +
                            "': includes nest deeper than 200 files, or more than 5000 are included: refused";
    return nullptr;
  }
  model->facts.bad_file = FileProblem("include '" + std::string(file) + "'", path);
  if (!model->facts.bad_file.empty()) return nullptr;
  auto doc = std::make_unique<XMLDocument>();
  if (doc->LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) return nullptr;
  const XMLElement* root = doc->RootElement();
  model->documents.push_back(std::move(doc));
  return root;
}

// attributes that hold names or text, where "inf" or "nan" is a word
bool IsTextAttribute(const char* element, const char* attribute) {
  static const char* kNames[] = {"name", "class", "childclass", "file", "objname", "objtype", "site", "joint", "body",
                                 "target", "type", "mesh", "material", "texture", "hfield", "model", "meshdir",
                                 "texturedir", "tendon", "actuator", "geom", "body1", "body2", "joint1", "joint2"};
  if (std::strcmp(element, "text") == 0) return true;
  for (const char* name : kNames) {
    if (std::strcmp(attribute, name) == 0) return true;
  }
  return false;
}

// the first token of a numeric attribute that is a number but not a finite one (nan, inf, 1e999)
void CheckFinite(Model* model, const XMLElement* e) {
  if (!model->facts.non_finite.empty()) return;
  for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
    if (IsTextAttribute(e->Name(), a->Name())) continue;
    std::istringstream in(a->Value());
    for (std::string word; in >> word;) {
      char* end = nullptr;
      const double x = std::strtod(word.c_str(), &end);
      if (end != word.c_str() && *end == '\0' && !std::isfinite(x)) {
        const char* name = e->Attribute("name");
        model->facts.non_finite = std::string(e->Name()) + (name ? " '" + std::string(name) + "'" : "") + " attribute " +
                                  a->Name() + "=\"" + a->Value() + "\"";
        return;
      }
    }
  }
}

void CollectClasses(Model* model, const XMLElement* element) {
  for (const XMLElement* e = element->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    CheckFinite(model, e);
    if (tag == "default") {
      model->classes[ClassOf(e)] = e;
      if (!ClassOf(e).empty()) model->facts.classes.insert(ClassOf(e));
    }
    // "flotilla/hull/<class>/<parameter>": the class's hull by name (the scene reads the values)
    if (tag == "numeric") {
      const std::string name = e->Attribute("name") ? e->Attribute("name") : "";
      const std::string prefix = "flotilla/hull/";
      const size_t slash = name.rfind('/');
      if (name.rfind(prefix, 0) == 0 && slash > prefix.size()) {
        model->named_types.emplace(name.substr(prefix.size(), slash - prefix.size()), name);
      }
    }
    if (IsInclude(tag)) {
      if (const XMLElement* root = Include(model, e)) {
        ++model->depth;
        const std::string outer = model->include;
        if (outer.empty()) model->include = e->Attribute("file");
        CollectClasses(model, root);
        model->include = outer;
        --model->depth;
      }
      continue;
    }
    if (!model->include.empty() && (tag == "numeric" || tag == "text" || tag == "tuple")) {
      if (const char* name = e->Attribute("name")) model->facts.included_custom.emplace(name, model->include);
    }
    if (tag == "compiler") {
      if (const char* dir = e->Attribute("meshdir")) model->meshdir = dir;
      if (const char* dir = e->Attribute("texturedir")) model->texturedir = dir;
      if (const char* strip = e->Attribute("strippath")) model->strippath = std::strcmp(strip, "true") == 0;
    }
    if (tag == "mesh" || tag == "skin" || tag == "hfield" || tag == "texture") {
      static const char* kFiles[] = {"file", "fileright", "fileleft", "fileup", "filedown", "filefront", "fileback"};
      for (const char* attribute : kFiles) {
        const char* file = e->Attribute(attribute);
        if (file && *file && (tag == "texture" || std::strcmp(attribute, "file") == 0)) {
          model->assets.push_back({tag, attribute, file, tag == "texture"});
        }
      }
    }
    CollectClasses(model, e);
  }
}

void Walk(Model* model, const XMLElement* element, const std::string& childclass, const std::string& body) {
  for (const XMLElement* e = element->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "default") continue;
    if (IsInclude(tag)) {
      if (const XMLElement* root = Include(model, e)) {
        ++model->depth;
        Walk(model, root, childclass, body);
        --model->depth;
      }
    } else if (tag == "body") {
      const char* name = e->Attribute("name");
      const char* cls = e->Attribute("childclass");
      Walk(model, e, cls ? cls : childclass, name ? name : "");
    } else if (tag == "geom" && !body.empty()) {
      const char* cls_attribute = e->Attribute("class");
      const std::string cls = cls_attribute ? cls_attribute : (childclass.empty() ? "main" : childclass);
      int count = -1;
      if (const char* user = e->Attribute("user")) {
        count = CountValues(user);
      } else {
        count = FromClass(*model, cls);
      }
      std::vector<int>& counts = model->facts.geom_user_counts[body];
      // the body's first geom with hull data is its hull (as FindVessels takes the first with user data)
      if (!model->seen_hull.count(body)) {
        if (const auto type = HullOf(*model, e, cls)) {
          model->seen_hull.insert(body);
          if (!type->empty()) model->facts.hull_types[body] = {static_cast<int>(counts.size()), *type};
        }
      }
      counts.push_back(count < 0 ? 0 : count);
    } else {
      Walk(model, e, childclass, body);
    }
  }
}

}  // namespace

MjcfFacts ReadMjcfFacts(const std::string& path, const std::string& text) {
  Model model;
  model.directory = path.substr(0, path.find_last_of('/') + 1);  // "" without a '/'

  auto doc = std::make_unique<XMLDocument>();
  if (doc->Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS || !doc->RootElement()) return {};
  const XMLElement* root = doc->RootElement();
  model.documents.push_back(std::move(doc));
  if (strcasecmp(root->Name(), "mujoco") != 0) {
    // MuJoCo would read a <robot> as URDF (and open its meshes): a scene is MJCF
    model.facts.bad_file = std::string("its root element is <") + root->Name() + ">: a scene is an MJCF file (<mujoco>)";
    return model.facts;
  }
  model.included = {path};
  CollectClasses(&model, root);
  model.included = {path};  // Walk reads the includes again
  CheckAssetFiles(&model);
  // a class with both forms is ambiguous: neither silently wins
  for (const auto& [type, numeric] : model.named_types) {
    auto it = model.classes.find(type);
    if (it == model.classes.end()) continue;  // the scene names the missing class
    if (const char* user = ClassUser(it->second); user && model.facts.hull_conflict.first.empty()) {
      model.facts.hull_conflict = {"default class '" + type + "'",
                                   "gives its geom user=\"" + std::string(user) + "\" and also a hull by name (custom numeric '" +
                                       numeric + "'); a vessel type gives its hull one way only"};
    }
  }
  Walk(&model, root, "", "");
  return model.facts;
}

std::string WithCustomElements(const std::string& text, const std::map<std::string, CustomValue>& elements) {
  XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) throw std::runtime_error(std::string("does not parse: ") + doc.ErrorStr());
  XMLElement* root = doc.FirstChildElement("mujoco");
  if (!root) throw std::runtime_error("has no <mujoco> element");
  XMLElement* custom = root->FirstChildElement("custom");
  if (!custom) custom = root->InsertNewChildElement("custom");
  for (const auto& [name, value] : elements) {
    std::string data = value.data;
    if (!value.text) {
      std::ostringstream out;
      out.precision(17);
      for (size_t i = 0; i < value.numbers.size(); ++i) out << (i ? " " : "") << value.numbers[i];
      data = out.str();
    }
    // the file's element of that name, of either kind, in any <custom>, goes
    for (XMLElement* c = root->FirstChildElement("custom"); c; c = c->NextSiblingElement("custom")) {
      for (XMLElement* e = c->FirstChildElement(); e;) {
        XMLElement* next = e->NextSiblingElement();
        const char* n = e->Attribute("name");
        if (n && name == n && (std::strcmp(e->Name(), "numeric") == 0 || std::strcmp(e->Name(), "text") == 0)) c->DeleteChild(e);
        e = next;
      }
    }
    XMLElement* e = custom->InsertNewChildElement(value.text ? "text" : "numeric");
    e->SetAttribute("name", name.c_str());
    e->SetAttribute("data", data.c_str());
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

}  // namespace flotilla::internal
