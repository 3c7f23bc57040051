#include "split.h"

#include <strings.h>
#include <sys/stat.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string_view>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace flotilla::internal {
namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

std::string Attribute(const XMLElement* e, const char* name) {
  const char* value = e->Attribute(name);
  return value ? value : "";
}

std::string Escape(const char* text) {
  std::string out;
  for (const char* c = text; *c; ++c) {
    switch (*c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += *c;
    }
  }
  return out;
}

// MuJoCo's reading of a list of reals: whitespace-separated, each a whole number
std::vector<double> Reals(const std::string& text, const std::string& element) {
  std::vector<double> values;
  std::istringstream in(text);
  for (std::string word; in >> word;) {
    char* end = nullptr;
    const double x = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0') throw std::runtime_error(element + ": '" + word + "' is not a number");
    values.push_back(x);
  }
  return values;
}

void ReadCustom(const XMLElement* custom, CustomSection* out) {
  for (const XMLElement* e = custom->FirstChildElement(); e; e = e->NextSiblingElement()) {
    CustomElement element;
    element.name = Attribute(e, "name");
    const std::string tag = e->Name();
    const std::string what = "custom " + tag + " '" + element.name + "'";
    if (tag == "numeric") {
      element.kind = CustomElement::kNumeric;
      element.numbers = Reals(Attribute(e, "data"), what + " data");
      // MuJoCo compiles every numeric in some part and refuses a bad size there; this only keeps
      // a huge one from being allocated first
      const std::vector<double> sizes = Reals(Attribute(e, "size"), what + " size");
      const double size = sizes.empty() ? -1 : sizes[0];
      if (sizes.size() > 1 || (size >= 0 && size < static_cast<double>(element.numbers.size())) || size > 1e6 ||
          size != std::floor(size)) {
        throw std::runtime_error(what + ": size=\"" + Attribute(e, "size") + "\" does not hold its data");
      }
      if (size > 0) element.numbers.resize(static_cast<size_t>(size), 0.0);
      if (element.numbers.empty()) throw std::runtime_error(what + ": has neither data nor a size");
    } else if (tag == "text") {
      element.kind = CustomElement::kText;
      element.text = Attribute(e, "data");
      if (element.text.empty()) throw std::runtime_error(what + ": has no data");
    } else if (tag == "tuple") {
      element.kind = CustomElement::kTuple;
      for (const XMLElement* item = e->FirstChildElement("element"); item; item = item->NextSiblingElement("element")) {
        const std::vector<double> prm = Reals(Attribute(item, "prm"), what + " element prm");
        if (prm.size() > 1) throw std::runtime_error(what + ": element prm=\"" + Attribute(item, "prm") + "\" has too much data");
        element.items.push_back({Attribute(item, "objtype"), Attribute(item, "objname"), prm.empty() ? 0.0 : prm[0]});
      }
    } else {
      throw std::runtime_error("custom: <" + tag + "> is not a custom element (numeric, text or tuple)");
    }
    out->push_back(std::move(element));
  }
}

// <compiler settotalmass>: MuJoCo would scale each part to the whole fleet's mass
bool ScalesMass(const XMLElement* e) {
  return std::strcmp(e->Name(), "compiler") == 0 && e->DoubleAttribute("settotalmass", -1) > 0;
}

// whether an element or any of its descendants is an <include>
bool HasInclude(const XMLElement* e) {
  for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (strcasecmp(c->Name(), "include") == 0 || HasInclude(c)) return true;  // as MuJoCo matches it
  }
  return false;
}

struct Reader {
  std::filesystem::path directory;
  std::vector<std::unique_ptr<XMLDocument>> documents;
  CustomSection custom;
  int depth = 0;

  // an included file: what it may hold in a split scene, and its custom elements in place
  bool Include(const XMLElement* include) {
    const std::string file = Attribute(include, "file");
    // as MuJoCo 2.2.2 joins them: the scene's directory, then the name, even one that starts with '/'
    const std::string d = directory.string();
    const std::string dir = d.empty() || d.back() == '/' ? d : d + "/";
    const std::string path = dir + file;
    struct stat st;
    if (file.empty() || stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || depth > 20 || documents.size() > 1000) return false;
    auto doc = std::make_unique<XMLDocument>();
    if (doc->LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS || !doc->RootElement()) return false;
    const XMLElement* root = doc->RootElement();
    documents.push_back(std::move(doc));
    for (const XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      if (strcasecmp(tag.c_str(), "include") == 0) {
        ++depth;
        const bool ok = Include(e);
        --depth;
        if (!ok) return false;
      } else if (tag == "custom") {
        for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
          if (std::strcmp(c->Name(), "tuple") == 0) return false;  // it would name bodies of every part
        }
        ReadCustom(e, &custom);
      } else if (tag != "compiler" && tag != "option" && tag != "size" && tag != "visual" && tag != "statistic" &&
                 tag != "default" && tag != "asset") {
        return false;
      } else if (HasInclude(e) || ScalesMass(e)) {
        return false;
      }
    }
    return true;
  }
};

// names of one type in a subtree -> its part; false when a name of any element repeats within
// its kind, which MuJoCo refuses but could not see across parts
bool Collect(const XMLElement* e, int part, std::unordered_map<std::string, int>* bodies,
             std::unordered_map<std::string, int>* joints, std::unordered_map<std::string, int>* sites,
             std::unordered_set<std::string>* all) {
  const std::string tag = e->Name();
  if (const char* name = e->Attribute("name"); name && !all->insert((tag == "freejoint" ? "joint" : tag) + ":" + name).second) {
    return false;
  }
  auto* names = tag == "body" ? bodies : tag == "joint" || tag == "freejoint" ? joints : tag == "site" ? sites : nullptr;
  if (names) {
    if (const char* name = e->Attribute("name")) names->emplace(name, part);
  }
  for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (!Collect(c, part, bodies, joints, sites, all)) return false;
  }
  return true;
}

}  // namespace

CustomSection CustomOfModel(const mjModel* m) {
  CustomSection section;
  auto name = [m](int type, int id) {
    const char* n = mj_id2name(m, type, id);
    return std::string(n ? n : "");
  };
  for (int i = 0; i < m->nnumeric; ++i) {
    CustomElement e;
    e.kind = CustomElement::kNumeric;
    e.name = name(mjOBJ_NUMERIC, i);
    e.numbers.assign(m->numeric_data + m->numeric_adr[i], m->numeric_data + m->numeric_adr[i] + m->numeric_size[i]);
    section.push_back(std::move(e));
  }
  for (int i = 0; i < m->ntext; ++i) {
    CustomElement e;
    e.kind = CustomElement::kText;
    e.name = name(mjOBJ_TEXT, i);
    e.text = m->text_data + m->text_adr[i];
    section.push_back(std::move(e));
  }
  for (int i = 0; i < m->ntuple; ++i) {
    CustomElement e;
    e.kind = CustomElement::kTuple;
    e.name = name(mjOBJ_TUPLE, i);
    for (int k = 0; k < m->tuple_size[i]; ++k) {
      const int adr = m->tuple_adr[i] + k;
      const char* type = mju_type2Str(m->tuple_objtype[adr]);
      e.items.push_back({type ? type : "", name(m->tuple_objtype[adr], m->tuple_objid[adr]), m->tuple_objprm[adr]});
    }
    section.push_back(std::move(e));
  }
  return section;
}

std::optional<SplitScene> Split(const std::string& text, const std::string& directory, int split_above,
                                int bodies_per_part) {
  XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) return std::nullopt;
  const XMLElement* root = doc.RootElement();
  if (!root || std::strcmp(root->Name(), "mujoco") != 0) return std::nullopt;
  const XMLElement* world = nullptr;
  for (const XMLElement* e = root->FirstChildElement("worldbody"); e; e = e->NextSiblingElement("worldbody")) {
    if (world) return std::nullopt;
    world = e;
  }
  if (!world) return std::nullopt;
  std::vector<const XMLElement*> bodies, statics;  // the world's top-level bodies; its geoms, lights ...
  for (const XMLElement* e = world->FirstChildElement(); e; e = e->NextSiblingElement()) {
    (std::strcmp(e->Name(), "body") == 0 ? bodies : statics).push_back(e);
  }
  if (static_cast<int>(bodies.size()) <= split_above || HasInclude(world)) return std::nullopt;
  if (world->FirstAttribute()) return std::nullopt;  // MuJoCo refuses them; a part would not see them
  for (const XMLElement* e : statics) {
    // a camera or light aimed at a body would miss it in the other parts
    if (std::strcmp(e->Name(), "frame") == 0 || e->FirstChildElement() || e->Attribute("target")) return std::nullopt;
  }

  Reader reader;
  reader.directory = directory;
  const int parts = static_cast<int>((bodies.size() + bodies_per_part - 1) / bodies_per_part);
  std::unordered_map<std::string, int> body_part, joint_part, site_part;
  std::unordered_set<std::string> element_names;  // "<tag>:<name>" of every named element in the world
  for (const XMLElement* e : statics) {
    if (const char* name = e->Attribute("name")) element_names.insert(std::string(e->Name()) + ":" + name);
  }
  for (size_t b = 0; b < bodies.size(); ++b) {
    if (!Collect(bodies[b], static_cast<int>(b) / bodies_per_part, &body_part, &joint_part, &site_part, &element_names)) {
      return std::nullopt;
    }
  }
  std::unordered_set<std::string> actuators;  // every actuator kind shares one name space
  // where MuJoCo compiles a numeric or text: "<body>/..." and "flotilla/shape/<body>" with the
  // body, the rest (a few: the scene's settings, the user's own) in the first part
  auto custom_part = [&](const std::string& name) {
    const std::string shape = "flotilla/shape/";
    if (name.rfind(shape, 0) == 0) {
      auto it = body_part.find(name.substr(shape.size()));
      return it == body_part.end() ? 0 : it->second;
    }
    const size_t slash = name.find('/');
    auto it = slash == std::string::npos ? body_part.end() : body_part.find(name.substr(0, slash));
    return it == body_part.end() ? 0 : it->second;
  };

  // the text around the parts' bodies, actuators and custom elements, in the file's order, into
  // the parts as it is printed (one printer: a fresh one per element is most of a large split)
  std::vector<std::string> texts(static_cast<size_t>(parts));
  tinyxml2::XMLPrinter printer(nullptr, true);
  auto put = [&texts](std::string_view piece, int part) {  // part -1: every part
    if (part >= 0) {
      texts[static_cast<size_t>(part)] += piece;
    } else {
      for (std::string& t : texts) t += piece;
    }
  };
  auto print = [&printer, &put](const XMLElement* e, int part) {
    printer.ClearBuffer();
    e->Accept(&printer);
    put(std::string_view(printer.CStr(), static_cast<size_t>(printer.CStrSize() - 1)), part);
  };
  std::string head = "<mujoco";
  for (const tinyxml2::XMLAttribute* a = root->FirstAttribute(); a; a = a->Next()) {
    head += std::string(" ") + a->Name() + "=\"" + Escape(a->Value()) + "\"";
  }
  put(head + ">", -1);
  for (const XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (strcasecmp(tag.c_str(), "include") == 0) {
      if (!reader.Include(e)) return std::nullopt;
      print(e, -1);
    } else if (tag == "worldbody") {
      put("<worldbody>", -1);
      for (const XMLElement* s : statics) print(s, -1);
      for (size_t b = 0; b < bodies.size(); ++b) print(bodies[b], static_cast<int>(b) / bodies_per_part);
      put("</worldbody>", -1);
    } else if (tag == "actuator") {
      if (HasInclude(e)) return std::nullopt;
      put("<actuator>", -1);
      for (const XMLElement* a = e->FirstChildElement(); a; a = a->NextSiblingElement()) {
        // with the body it drives; one that names nothing of a body goes to the first part
        int part = 0;
        for (const auto& [attribute, names] : {std::pair{"joint", &joint_part}, {"jointinparent", &joint_part},
                                               {"site", &site_part}, {"refsite", &site_part}, {"body", &body_part},
                                               {"cranksite", &site_part}, {"slidersite", &site_part}}) {
          if (const char* name = a->Attribute(attribute)) {
            if (auto it = names->find(name); it != names->end()) part = it->second;
          }
        }
        if (a->Attribute("tendon")) return std::nullopt;
        if (const char* name = a->Attribute("name"); name && !actuators.insert(name).second) return std::nullopt;
        print(a, part);
      }
      put("</actuator>", -1);
    } else if (tag == "custom") {
      if (HasInclude(e)) return std::nullopt;
      ReadCustom(e, &reader.custom);
      // a vessel's own numerics go with it (its disturbance is read with the vessel)
      put("<custom>", -1);
      for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        if (std::strcmp(c->Name(), "tuple") != 0) print(c, custom_part(Attribute(c, "name")));
      }
      put("</custom>", -1);
    } else if (tag == "size") {
      // the stack the file asks for is for the whole fleet: a part gets its share
      XMLDocument scratch;
      XMLElement* size = e->DeepClone(&scratch)->ToElement();
      const long nstack = e->Int64Attribute("nstack", -1);
      if (nstack > 0) {
        const long share = nstack / parts + 1000L * bodies_per_part;
        size->SetAttribute("nstack", static_cast<int64_t>(std::min(nstack, share)));
      }
      print(size, -1);
    } else if (tag == "compiler" || tag == "option" || tag == "visual" || tag == "statistic" || tag == "default" ||
               tag == "asset") {
      if (HasInclude(e) || ScalesMass(e)) return std::nullopt;
      print(e, -1);
    } else {
      return std::nullopt;  // sensors, tendons, equalities, contacts, keyframes: they may join bodies
    }
  }
  put("</mujoco>", -1);

  // a repeated custom name: MuJoCo refuses it, so the whole file goes to MuJoCo; so do tuples
  // of objects other than bodies, which only MuJoCo resolves (no part compiles tuples)
  std::unordered_set<std::string> custom_names[3];
  for (const CustomElement& e : reader.custom) {
    if (!custom_names[e.kind].insert(e.name).second) return std::nullopt;
    if (e.kind != CustomElement::kTuple) continue;
    if (e.name.empty()) return std::nullopt;
    for (const CustomElement::Item& item : e.items) {
      if (item.objtype != "body") return std::nullopt;
      // MuJoCo refuses an unknown object too; the scene names a triangle's own way
      if (!element_names.count("body:" + item.objname) && e.name.rfind("flotilla/triangle/", 0) != 0) {
        throw std::runtime_error("custom tuple '" + e.name + "': element '" + item.objname + "': no body has that name");
      }
    }
  }
  SplitScene split;
  split.bodies = static_cast<int>(bodies.size());
  split.custom = std::move(reader.custom);
  split.parts = std::move(texts);
  return split;
}

}  // namespace flotilla::internal
