// Scene loading: the paper scene, and one test per validation error, each naming the element.
#include "flotilla/scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <sys/stat.h>
#include <unistd.h>

#include "flotilla/check_report.h"
#include "flotilla/generate.h"
#include "test_support.h"

namespace flotilla {
namespace {

using testing::SceneXml;
using testing::VesselBody;
using testing::VesselMotors;
using testing::WriteTempXml;

// a paper-like square of four vessels: 1 and 2 leaders
struct SceneParts {
  std::string leaders = "<text name=\"flotilla/leaders\" data=\"usv1 usv2\"/>";
  std::string v0 = "<numeric name=\"flotilla/v0\" data=\"0.4 0.1\"/>";
  std::string gains = "<numeric name=\"flotilla/velocity_gains\" data=\"3 1.5 0.15 2\"/>";
  std::string triangles =
      "<tuple name=\"flotilla/triangle/214\"><element objtype=\"body\" objname=\"usv2\" prm=\"45\"/>"
      "<element objtype=\"body\" objname=\"usv1\" prm=\"90\"/><element objtype=\"body\" objname=\"usv4\" prm=\"45\"/></tuple>"
      "<tuple name=\"flotilla/triangle/243\"><element objtype=\"body\" objname=\"usv2\" prm=\"45\"/>"
      "<element objtype=\"body\" objname=\"usv4\" prm=\"45\"/><element objtype=\"body\" objname=\"usv3\" prm=\"90\"/></tuple>";
  std::string extra_bodies;
  std::string extra_motors;
  std::string extra_custom;
  std::string usv3_type = "paper_usv";
  std::string usv3 = VesselBody("usv3", usv3_type, -2, 9, 0);  // replaced by usv3_type when that is set
  std::string defaults;  // the test's own default classes

  std::string Xml() const {
    const std::string third = usv3_type == "paper_usv" ? usv3 : VesselBody("usv3", usv3_type, -2, 9, 0);
    std::string bodies = VesselBody("usv1", "paper_usv", 3.6, 5, 0) + VesselBody("usv2", "paper_usv", 3.6, 10, 0) +
                         third + VesselBody("usv4", "paper_usv", -2, 4, 0) + extra_bodies;
    std::string motors =
        VesselMotors("usv1") + VesselMotors("usv2") + VesselMotors("usv3") + VesselMotors("usv4") + extra_motors;
    return SceneXml(bodies, motors,
                    leaders + v0 + gains + triangles + extra_custom +
                        (defaults.empty() ? "" : "</custom><default>" + defaults + "</default><custom>"));
  }
};

// A vessel type of the test's own, "skiff", its hull by name: the paper's values unless changed.
struct Skiff {
  std::vector<std::pair<std::string, std::string>> values = {{"m11", "220"}, {"m22", "295"}, {"m33", "745"},
                                                             {"m23", "3"},   {"d11", "75"},  {"d22", "105"},
                                                             {"d33", "50"},  {"d23", "-25"}, {"l", "1.4"}};
  std::string geom;    // more attributes of its geom
  std::string nested;  // default classes inside it

  Skiff& Set(const std::string& name, const std::string& value) {
    for (auto& [n, v] : values) {
      if (n == name) v = value;
    }
    return *this;
  }
  Skiff& Remove(const std::string& name) {
    values.erase(std::remove_if(values.begin(), values.end(), [&](const auto& nv) { return nv.first == name; }), values.end());
    return *this;
  }
  std::string Defaults() const {
    return "<default class=\"skiff\"><geom type=\"box\" size=\"1 0.4 0.2\" mass=\"150\" " + geom +
           "/><site type=\"sphere\" size=\"0.05\"/>" + nested + "</default>";
  }
  std::string Numerics() const {
    std::string out;
    for (const auto& [name, value] : values) {
      out += "<numeric name=\"flotilla/hull/skiff/" + name + "\" data=\"" + value + "\"/>";
    }
    return out;
  }
  // usv3 of this type in a valid scene
  SceneParts Parts(const std::string& type = "skiff") const {
    SceneParts parts;
    parts.usv3_type = type;
    parts.defaults = Defaults();
    parts.extra_custom = Numerics();
    return parts;
  }
};

// loads and returns the error message ("" when it loaded)
std::string LoadError(const SceneParts& parts, std::string* path_out = nullptr) {
  try {
    if (path_out) {
      *path_out = WriteTempXml(parts.Xml());
      Scene::Load(*path_out);
    } else {
      testing::LoadSceneXml(parts.Xml());
    }
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)

TEST(SceneLoad, ValidSceneLoads) {
  std::string path;
  EXPECT_EQ(LoadError(SceneParts{}, &path), "");
  const Scene scene = Scene::Load(path);
  EXPECT_EQ(scene.agents().size(), 4u);
  EXPECT_EQ(scene.formation().leaders(), (std::vector<int>{0, 1}));
  EXPECT_EQ(scene.formation().triangles().size(), 2u);
}

TEST(SceneLoad, PaperScene) {
  const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/paper_four_usv.xml");
  const RigidityReport report = scene.formation().Rigidity();
  EXPECT_EQ(report.rank, 4);
  EXPECT_TRUE(report.lff_positive_definite);
  const Eigen::VectorXd desired = scene.DesiredAtStart();
  EXPECT_NEAR(desired(0), 5, 1e-9);  // h1(0) as printed
  EXPECT_NEAR(desired(1), 5, 1e-9);
  EXPECT_NEAR(desired(2), 5, 1e-9);  // h2(0)
  EXPECT_NEAR(desired(3), 10, 1e-9);
  EXPECT_NEAR(desired(4), 0, 1e-9);  // h3*(0)
  EXPECT_NEAR(desired(5), 10, 1e-9);
  EXPECT_NEAR(desired(6), 0, 1e-9);  // h4*(0)
  EXPECT_NEAR(desired(7), 5, 1e-9);
  EXPECT_EQ((*scene.gains("velocity"))["gamma"], 2);
  EXPECT_EQ((*scene.gains("no-velocity"))["k2"], 5);
  // the paper's disturbance bound: |δu| <= 110/220 dominates (l m22 - m23) 200 / det = 0.373
  const nlohmann::json report_json = CheckReport(scene, 0);
  EXPECT_NEAR(report_json["agents"][2]["disturbance_bound"].get<double>(), 0.5, 1e-12);
  EXPECT_TRUE(report_json["agents"][2]["theorem1"]["holds"].get<bool>());
  EXPECT_TRUE(report_json["agents"][2]["theorem2"]["holds"].get<bool>());
  EXPECT_TRUE(report_json["agents"][2]["internal_stability"]["holds"].get<bool>());
}

TEST(DisturbanceBound, LateralChannelMixesSwayAndYaw) {
  HullParameters p = HullParameters::FromArray(std::array<double, 9>{220, 295, 745, 3, 75, 105, 50, -25, 1.4}.data());
  Disturbance w;
  w.r.constant = 1000;  // only yaw: the lateral channel sees (l m22 - m23) w_r / det
  const double det = 295.0 * 745 - 9;
  EXPECT_NEAR(DisturbanceBound(p, w), (1.4 * 295 - 3) * 1000 / det, 1e-12);
  w.r.constant = 0;
  w.v.constant = 100;  // δ_v is (m33 w_v - m23 w_r)/det, δ_r carries -m23 w_v/det
  EXPECT_NEAR(DisturbanceBound(p, w), (745 - 1.4 * 3) * 100 / det, 1e-12);
}

TEST(SceneErrors, FewerThanTwoLeaders) {
  SceneParts parts;
  parts.leaders = "<text name=\"flotilla/leaders\" data=\"usv1\"/>";
  const std::string error = LoadError(parts);
  EXPECT_HAS(error, "custom text 'flotilla/leaders'");
  EXPECT_HAS(error, "at least 2");
}

TEST(SceneErrors, FollowerInNoTriangle) {
  SceneParts parts;
  parts.extra_bodies = VesselBody("usv5", "paper_usv", 8, 8, 0);
  parts.extra_motors = VesselMotors("usv5");
  const std::string error = LoadError(parts);
  EXPECT_HAS(error, "body 'usv5'");
  EXPECT_HAS(error, "follower in no triangle");
}

TEST(SceneErrors, UnknownVesselName) {
  SceneParts parts;
  parts.leaders = "<text name=\"flotilla/leaders\" data=\"usv1 usv9\"/>";
  std::string error = LoadError(parts);
  EXPECT_HAS(error, "custom text 'flotilla/leaders'");
  EXPECT_HAS(error, "'usv9' is not a vessel");
  // a triangle naming a body that is not a vessel
  parts = SceneParts{};
  parts.extra_bodies = "<body name=\"buoy\" pos=\"1 1 0\"><geom type=\"sphere\" size=\"0.2\"/></body>";
  parts.extra_custom = "<tuple name=\"flotilla/triangle/bad\"><element objtype=\"body\" objname=\"usv2\" prm=\"45\"/>"
                       "<element objtype=\"body\" objname=\"buoy\" prm=\"90\"/><element objtype=\"body\" objname=\"usv3\" prm=\"45\"/></tuple>";
  error = LoadError(parts);
  EXPECT_HAS(error, "custom tuple 'flotilla/triangle/bad'");
  EXPECT_HAS(error, "'buoy' is not a vessel");
  // a name MuJoCo itself does not know
  parts.extra_custom = "<tuple name=\"flotilla/triangle/bad\"><element objtype=\"body\" objname=\"usv7\" prm=\"45\"/></tuple>";
  error = LoadError(parts);
  EXPECT_HAS(error, "not a loadable MJCF model");
  EXPECT_HAS(error, "usv7");
}

TEST(SceneErrors, DegenerateTriangle) {
  SceneParts parts;
  // angles that do not sum to 180
  parts.extra_custom = "<tuple name=\"flotilla/triangle/x\"><element objtype=\"body\" objname=\"usv1\" prm=\"60\"/>"
                       "<element objtype=\"body\" objname=\"usv3\" prm=\"60\"/><element objtype=\"body\" objname=\"usv4\" prm=\"70\"/></tuple>";
  std::string error = LoadError(parts);
  EXPECT_HAS(error, "custom tuple 'flotilla/triangle/x'");
  EXPECT_HAS(error, "sum to 190");
  // an angle of 180: collinear
  parts.extra_custom = "<tuple name=\"flotilla/triangle/x\"><element objtype=\"body\" objname=\"usv1\" prm=\"180\"/>"
                       "<element objtype=\"body\" objname=\"usv3\" prm=\"-1e-9\"/><element objtype=\"body\" objname=\"usv4\" prm=\"1e-9\"/></tuple>";
  error = LoadError(parts);
  EXPECT_HAS(error, "custom tuple 'flotilla/triangle/x'");
  EXPECT_HAS(error, "outside (0, 180)");
  // collinear nominal shape
  parts.extra_custom = "<tuple name=\"flotilla/triangle/x\"><element objtype=\"body\" objname=\"usv1\"/>"
                       "<element objtype=\"body\" objname=\"usv3\"/><element objtype=\"body\" objname=\"usv4\"/></tuple>"
                       "<numeric name=\"flotilla/shape/usv1\" data=\"0 0\"/><numeric name=\"flotilla/shape/usv3\" data=\"1 1\"/>"
                       "<numeric name=\"flotilla/shape/usv4\" data=\"2 2\"/>";
  error = LoadError(parts);
  EXPECT_HAS(error, "custom tuple 'flotilla/triangle/x'");
  EXPECT_HAS(error, "degenerate");
}

TEST(SceneErrors, InconsistentOrientation) {
  SceneParts parts;
  // Δ214 of the nominal square listed counter-clockwise (2, 4, 1)
  parts.triangles =
      "<tuple name=\"flotilla/triangle/241\"><element objtype=\"body\" objname=\"usv2\"/>"
      "<element objtype=\"body\" objname=\"usv4\"/><element objtype=\"body\" objname=\"usv1\"/></tuple>"
      "<tuple name=\"flotilla/triangle/243\"><element objtype=\"body\" objname=\"usv2\"/>"
      "<element objtype=\"body\" objname=\"usv4\"/><element objtype=\"body\" objname=\"usv3\"/></tuple>"
      "<numeric name=\"flotilla/shape/usv1\" data=\"1.5 0\"/><numeric name=\"flotilla/shape/usv2\" data=\"1.5 1.5\"/>"
      "<numeric name=\"flotilla/shape/usv3\" data=\"0 1.5\"/><numeric name=\"flotilla/shape/usv4\" data=\"0 0\"/>";
  const std::string error = LoadError(parts);
  EXPECT_HAS(error, "custom tuple 'flotilla/triangle/241'");
  EXPECT_HAS(error, "counter-clockwise");
}

TEST(SceneErrors, InconsistentWithLeaders) {
  // three leaders whose start does not match the angles
  SceneParts parts;
  parts.leaders = "<text name=\"flotilla/leaders\" data=\"usv1 usv2 usv3\"/>";
  const std::string error = LoadError(parts);
  EXPECT_HAS(error, "custom tuples 'flotilla/triangle...'");
  EXPECT_HAS(error, "cannot all hold");
}

TEST(SceneErrors, NotAngleRigid) {
  SceneParts parts;
  // only Δ214: usv3 hangs in no triangle, so make it a triangle that shares only a vertex
  parts.triangles =
      "<tuple name=\"flotilla/triangle/214\"><element objtype=\"body\" objname=\"usv2\" prm=\"45\"/>"
      "<element objtype=\"body\" objname=\"usv1\" prm=\"90\"/><element objtype=\"body\" objname=\"usv4\" prm=\"45\"/></tuple>"
      "<tuple name=\"flotilla/triangle/435\"><element objtype=\"body\" objname=\"usv4\" prm=\"60\"/>"
      "<element objtype=\"body\" objname=\"usv3\" prm=\"60\"/><element objtype=\"body\" objname=\"usv5\" prm=\"60\"/></tuple>";
  parts.extra_bodies = VesselBody("usv5", "paper_usv", -6, 6, 0);
  parts.extra_motors = VesselMotors("usv5");
  const std::string error = LoadError(parts);
  EXPECT_HAS(error, "not angle rigid");
  EXPECT_HAS(error, "rank of R_A is 4, needs 2n - 4 = 6");
}

TEST(SceneErrors, MissingOrMalformedValue) {
  SceneParts parts;
  parts.v0 = "";
  std::string error = LoadError(parts);
  EXPECT_HAS(error, "custom numeric 'flotilla/v0'");
  EXPECT_HAS(error, "missing");
  parts.v0 = "<numeric name=\"flotilla/v0\" data=\"0.4 0.1 7\"/>";
  error = LoadError(parts);
  EXPECT_HAS(error, "custom numeric 'flotilla/v0'");
  EXPECT_HAS(error, "data=\"0.4 0.1 7\" has 3 numbers, needs 2");
  parts = SceneParts{};
  parts.gains = "<numeric name=\"flotilla/velocity_gains\" data=\"3 -1.5 0.15 2\"/>";
  error = LoadError(parts);
  EXPECT_HAS(error, "custom numeric 'flotilla/velocity_gains'");
  EXPECT_HAS(error, "k_P = -1.5");
  parts = SceneParts{};
  parts.extra_custom = "<text name=\"flotilla/law\" data=\"pid\"/>";
  error = LoadError(parts);
  EXPECT_HAS(error, "custom text 'flotilla/law'");
  EXPECT_HAS(error, "'pid'");
}

TEST(SceneLoad, FromAStringAsFromTheFile) {
  // the shipped scene's text, as if it were a file elsewhere in scenes/: the same scene
  const std::string path = testing::SourceDir() + "/scenes/paper_four_usv.xml";
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Scene file = Scene::Load(path);
  const Scene string = Scene::LoadFromString(text, testing::SourceDir() + "/scenes/no_such_file.xml");
  EXPECT_EQ(string.path(), testing::SourceDir() + "/scenes/no_such_file.xml");
  ASSERT_EQ(string.agents().size(), file.agents().size());
  for (size_t a = 0; a < file.agents().size(); ++a) {
    EXPECT_EQ(string.agents()[a].name, file.agents()[a].name);
    EXPECT_EQ(string.agents()[a].initial.x, file.agents()[a].initial.x);
    EXPECT_EQ(string.agents()[a].initial.psi, file.agents()[a].initial.psi);
    EXPECT_EQ(string.vessels()[a].hull.m11, file.vessels()[a].hull.m11);
  }
  EXPECT_EQ(string.DesiredAtStart(), file.DesiredAtStart());
  EXPECT_EQ(string.timestep(), file.timestep());
  EXPECT_EQ(string.fnv1a64(), file.fnv1a64());  // of the bytes loaded, not of what is at the path
  // where the includes are not: the message names the path given
  try {
    Scene::LoadFromString(text, "/somewhere/else.xml");
    FAIL() << "loaded with its includes missing";
  } catch (const SceneError& e) {
    EXPECT_HAS(std::string(e.what()), "/somewhere/else.xml");
  }
  // with a value given, and wrong: the message names the path and the element
  CustomValues values;
  values["flotilla/duration"] = CustomValue{false, {-1}, ""};
  try {
    Scene::LoadFromString(text, path, values);
    FAIL() << "loaded a negative duration";
  } catch (const SceneError& e) {
    EXPECT_HAS(std::string(e.what()), path + ": custom numeric 'flotilla/duration': -1 s must be > 0");
  }
  // what MuJoCo would compile silently is read from the text too
  std::string nan = text;
  const std::string usv1 = "name=\"usv1\" pos=\"3.6418004998";
  ASSERT_NE(nan.find(usv1), std::string::npos);
  nan.replace(nan.find(usv1), usv1.size(), "name=\"usv1\" pos=\"nan");
  try {
    Scene::LoadFromString(nan, path);
    FAIL() << "loaded a NaN position";
  } catch (const SceneError& e) {
    EXPECT_HAS(std::string(e.what()), "holds a value that is not a finite number");
  }
}

// a large scene's facts come before its split: an include that is a FIFO is refused by the facts,
// and the split does not open it (it would block)
TEST(SceneErrors, ALargeScenesFactsComeBeforeItsSplit) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / ("flotilla_large_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir / "scenes");
  std::error_code ignored;
  std::filesystem::create_directory_symlink(testing::SourceDir() + "/models", dir / "models", ignored);
  const std::string fifo = (dir / "scenes" / "fifo.xml").string();
  ::unlink(fifo.c_str());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  GenerateOptions options;
  options.vessels = 1200;
  options.models_dir = "../models";
  std::string text = GenerateScene(options);
  const std::string at = "<worldbody>";
  ASSERT_NE(text.find(at), std::string::npos);
  text.insert(text.find(at), "<include file=\"fifo.xml\"/>");
  try {
    Scene::LoadFromString(text, (dir / "scenes" / "large.xml").string());
    FAIL() << "loaded a scene that includes a FIFO";
  } catch (const SceneError& e) {
    EXPECT_HAS(std::string(e.what()), "include 'fifo.xml'");
    EXPECT_HAS(std::string(e.what()), "is not a regular file");
  }
  // and a large scene loads as it did
  const Scene scene = Scene::LoadFromString(GenerateScene(options), (dir / "scenes" / "large.xml").string());
  EXPECT_EQ(scene.agents().size(), 1200u);
  EXPECT_TRUE(scene.split());
}

TEST(SceneErrors, NotMjcf) {
  const std::string path = WriteTempXml("this is not xml at all {");
  try {
    Scene::Load(path);
    FAIL() << "loaded";
  } catch (const SceneError& e) {
    EXPECT_HAS(std::string(e.what()), path);
    EXPECT_HAS(std::string(e.what()), "not a loadable MJCF model");
  }
  try {
    Scene::Load("/nonexistent/scene.xml");
    FAIL() << "loaded";
  } catch (const SceneError& e) {
    EXPECT_HAS(std::string(e.what()), "/nonexistent/scene.xml");
  }
}

TEST(SceneErrors, BadHullParametersNameTheFile) {
  SceneParts parts;
  parts.extra_bodies = "<body name=\"usv5\" childclass=\"paper_usv\"><joint class=\"vessel_x\"/><joint class=\"vessel_y\"/>"
                       "<joint class=\"vessel_yaw\"/><geom user=\"220 295 745 3 -75 105 50 -25 1.4\"/><site name=\"usv5\"/></body>";
  std::string path;
  const std::string error = LoadError(parts, &path);
  EXPECT_HAS(error, path);
  EXPECT_HAS(error, "vessel 'usv5'");
  EXPECT_HAS(error, "d11 = -75");
}

//---------------------------------------------------------------------------------------------
// hulls by name: custom numerics flotilla/hull/<type>/<parameter> for the class <type>

TEST(NamedHull, ShippedTypesGiveTheirHullsByName) {
  std::string path;
  ASSERT_EQ(LoadError(SceneParts{}, &path), "");
  const Scene scene = Scene::Load(path);
  // monohull_ship.xml is included too and used by no body: that is fine
  ASSERT_EQ(scene.named_hulls().size(), 4u);
  EXPECT_EQ(scene.named_hulls().at("usv3").type, "paper_usv");
  EXPECT_EQ(scene.named_hulls().at("usv3").geom, 0);
  const HullParameters& p = scene.vessels()[2].hull;
  EXPECT_EQ(p.m11, 220);
  EXPECT_EQ(p.m23, 3);
  EXPECT_EQ(p.d23, -25);
  EXPECT_EQ(p.l, 1.4);
}

TEST(NamedHull, OwnTypeNestedClassesAndGeomClass) {
  Skiff skiff;
  skiff.Set("d11", "80");
  // a nested class inherits the named hull; one with its own user= overrides it, as MuJoCo's defaults do
  skiff.nested = "<default class=\"skiff_red\"><geom rgba=\"1 0 0 1\"/></default>"
                 "<default class=\"skiff_nine\"><geom user=\"220 295 745 3 75 105 50 -25 1.1\"/></default>";
  for (const std::string type : {"skiff", "skiff_red"}) {
    std::string path;
    ASSERT_EQ(LoadError(skiff.Parts(type), &path), "") << type;
    const Scene scene = Scene::Load(path);
    EXPECT_EQ(scene.vessels()[2].hull.d11, 80) << type;
    EXPECT_EQ(scene.named_hulls().at("usv3").type, "skiff") << type;
  }
  std::string path;
  ASSERT_EQ(LoadError(skiff.Parts("skiff_nine"), &path), "");
  Scene scene = Scene::Load(path);
  EXPECT_EQ(scene.vessels()[2].hull.l, 1.1);
  EXPECT_EQ(scene.named_hulls().count("usv3"), 0u);
  // the geom's own class comes before the body's childclass
  SceneParts parts;
  parts.usv3 = "<body name=\"usv3\" pos=\"-2 9 0\" childclass=\"paper_usv\"><joint class=\"vessel_x\"/>"
               "<joint class=\"vessel_y\"/><joint class=\"vessel_yaw\"/><geom class=\"monohull_ship\"/>"
               "<site name=\"usv3\"/></body>";
  ASSERT_EQ(LoadError(parts, &path), "");
  scene = Scene::Load(path);
  EXPECT_EQ(scene.vessels()[2].hull.m11, 200);
  EXPECT_EQ(scene.named_hulls().at("usv3").type, "monohull_ship");
}

TEST(NamedHull, TheGeomsOwnUserDataComesFirst) {
  // what an explicit user= in a scene meant before the models named their hulls, it still means
  SceneParts parts;
  parts.usv3 = "<body name=\"usv3\" pos=\"-2 9 0\" childclass=\"paper_usv\"><joint class=\"vessel_x\"/>"
               "<joint class=\"vessel_y\"/><joint class=\"vessel_yaw\"/>"
               "<geom user=\"220 295 745 3 75 105 50 -25 2\"/><site name=\"usv3\"/></body>";
  std::string path;
  ASSERT_EQ(LoadError(parts, &path), "");
  const Scene scene = Scene::Load(path);
  EXPECT_EQ(scene.vessels()[2].hull.l, 2);
  EXPECT_EQ(scene.named_hulls().count("usv3"), 0u);
  EXPECT_EQ(scene.vessels()[3].hull.l, 1.4);  // its neighbours keep the type's
}

TEST(NamedHull, TheHullIsTheFirstGeomWithHullData) {
  SceneParts parts;
  parts.usv3 = "<body name=\"usv3\" pos=\"-2 9 0\" childclass=\"paper_usv\"><joint class=\"vessel_x\"/>"
               "<joint class=\"vessel_y\"/><joint class=\"vessel_yaw\"/><geom class=\"main\" type=\"sphere\" "
               "size=\"0.1\"/><geom/><site name=\"usv3\"/></body>";
  std::string path;
  ASSERT_EQ(LoadError(parts, &path), "");
  const Scene scene = Scene::Load(path);
  EXPECT_EQ(scene.named_hulls().at("usv3").geom, 1);
  const int body = scene.vessels()[2].body;
  EXPECT_EQ(scene.vessels()[2].hull_geom, scene.model()->body_geomadr[body] + 1);
}

// every vessel's footprint is its hull geom as the plane cuts it, at the geom's place in the body
TEST(Footprints, AreTheHullGeomsCutByThePlane) {
  const Scene paper = Scene::Load(testing::SourceDir() + "/scenes/paper_four_usv.xml");
  for (size_t a = 0; a < paper.agents().size(); ++a) {
    const Footprint& f = paper.footprint(a);
    EXPECT_EQ(f.core, Footprint::Core::kRectangle);
    EXPECT_EQ(f.a, 1.2);
    EXPECT_EQ(f.b, 0.45);
    EXPECT_EQ(f.offset.norm(), 0);
    EXPECT_EQ(f.yaw, 0);
  }
  const Scene cybership = Scene::Load(testing::SourceDir() + "/scenes/cybership2_four.xml");
  EXPECT_EQ(cybership.footprint(0).core, Footprint::Core::kEllipse);
  EXPECT_EQ(cybership.footprint(0).a, 0.6275);
  EXPECT_EQ(cybership.footprint(0).b, 0.145);
  const std::string hull = "<geom/><site name=\"usv3\"/>";
  // the body's inertia given, so that the geom's shape and place are the footprint's alone
  const std::string inertial = "<inertial pos=\"0 0 0\" mass=\"180\" diaginertia=\"15 90 98.55\"/>";
  const Scene turned = testing::LoadSceneXml(
      testing::ShippedSceneWith("paper_four_usv.xml", hull, inertial + "<geom pos=\"0.3 0.1 0\" euler=\"0 0 30\"/><site name=\"usv3\"/>"));
  EXPECT_NEAR(turned.footprint(2).yaw, M_PI / 6, 1e-12);
  EXPECT_EQ(turned.footprint(2).offset, Eigen::Vector2d(0.3, 0.1));
  const Scene lying = testing::LoadSceneXml(testing::ShippedSceneWith(
      "paper_four_usv.xml", hull, inertial + "<geom type=\"capsule\" size=\"0.45 0.8\" euler=\"0 90 0\"/><site name=\"usv3\"/>"));
  EXPECT_EQ(lying.footprint(2).core, Footprint::Core::kSegment);
  EXPECT_NEAR(lying.footprint(2).a, 0.8, 1e-12);
  EXPECT_NEAR(lying.footprint(2).radius, 0.45, 1e-12);
  EXPECT_NEAR(lying.footprint(2).yaw, 0, 1e-12);
  const Scene upright = testing::LoadSceneXml(testing::ShippedSceneWith(
      "paper_four_usv.xml", hull, inertial + "<geom type=\"cylinder\" size=\"0.6 0.2\"/><site name=\"usv3\"/>"));
  EXPECT_EQ(upright.footprint(2).core, Footprint::Core::kPoint);
  EXPECT_EQ(upright.footprint(2).radius, 0.6);
}

TEST(Footprints, ATiltedHullIsRefusedNamingTheVessel) {
  try {
    testing::LoadSceneXml(testing::ShippedSceneWith("paper_four_usv.xml", "<geom/><site name=\"usv3\"/>",
                                                    "<inertial pos=\"0 0 0\" mass=\"180\" diaginertia=\"15 90 98.55\"/><geom euler=\"10 0 0\"/><site name=\"usv3\"/>"));
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_HAS(std::string(e.what()), "vessel 'usv3': its hull: its geom is tilted out of the plane");
  }
}

TEST(NamedHullErrors, MissingParameter) {
  std::string path;
  std::string error = LoadError(Skiff().Remove("d23").Parts(), &path);
  EXPECT_HAS(error, path);
  EXPECT_HAS(error, "custom numeric 'flotilla/hull/skiff/d23': missing");
  EXPECT_HAS(error, "needs all nine");
  // also for a type no body uses: the model file is wrong whichever scene includes it
  error = LoadError(Skiff().Remove("l").Parts("paper_usv"));
  EXPECT_HAS(error, "custom numeric 'flotilla/hull/skiff/l': missing");
}

TEST(NamedHullErrors, UnknownParameterSuggestsTheName) {
  SceneParts parts = Skiff().Parts();
  parts.extra_custom += "<numeric name=\"flotilla/hull/skiff/d12\" data=\"7\"/>";
  std::string path;
  std::string error = LoadError(parts, &path);
  EXPECT_HAS(error, path);
  EXPECT_HAS(error, "custom numeric 'flotilla/hull/skiff/d12': 'd12' is not a hull parameter");
  EXPECT_HAS(error, "did you mean 'flotilla/hull/skiff/d11'?");
  // the matrices are symmetric: the names give the upper triangle
  parts = Skiff().Parts();
  parts.extra_custom += "<numeric name=\"flotilla/hull/skiff/m32\" data=\"3\"/>";
  EXPECT_HAS(LoadError(parts), "did you mean 'flotilla/hull/skiff/m23'?");
  parts = Skiff().Remove("l").Parts();
  parts.extra_custom += "<numeric name=\"flotilla/hull/skiff/L\" data=\"1.4\"/>";
  error = LoadError(parts);
  EXPECT_HAS(error, "custom numeric 'flotilla/hull/skiff/L'");
  EXPECT_HAS(error, "did you mean 'flotilla/hull/skiff/l'?");
}

// the optional parameters: d32 and the nonlinear damping (CyberShip II's form)
TEST(NamedHull, OptionalDampingParameters) {
  SceneParts parts = Skiff().Parts();
  parts.extra_custom += "<numeric name=\"flotilla/hull/skiff/d32\" data=\"-0.5\"/>"
                        "<numeric name=\"flotilla/hull/skiff/d22_v\" data=\"36\"/>"
                        "<numeric name=\"flotilla/hull/skiff/d33_v\" data=\"-0.08\"/>";
  std::string path;
  ASSERT_EQ(LoadError(parts, &path), "");
  const Scene scene = Scene::Load(path);
  const HullParameters& p = scene.vessels()[2].hull;
  EXPECT_EQ(p.D32(), -0.5);
  EXPECT_EQ(p.d23, -25);
  EXPECT_EQ(p.d22_v, 36);
  EXPECT_EQ(p.d33_v, -0.08);  // a cross term of the published form may have either sign
  EXPECT_TRUE(p.has_nonlinear_damping());
  // without them: d32 is d23, no nonlinear terms
  ASSERT_EQ(LoadError(Skiff().Parts(), &path), "");
  const Scene plain = Scene::Load(path);
  const HullParameters& q = plain.vessels()[2].hull;
  EXPECT_EQ(q.D32(), q.d23);
  EXPECT_FALSE(q.has_nonlinear_damping());
}

TEST(NamedHullErrors, OptionalParametersAreChecked) {
  auto with = [](const std::string& extra) {
    SceneParts parts = Skiff().Parts();
    parts.extra_custom += extra;
    return LoadError(parts);
  };
  std::string error = with("<numeric name=\"flotilla/hull/skiff/d11_u\" data=\"-1\"/>");
  EXPECT_HAS(error, "hull parameter d11_u = -1 is negative damping (custom numeric 'flotilla/hull/skiff/d11_u')");
  EXPECT_HAS(with("<numeric name=\"flotilla/hull/skiff/d22_v\" data=\"-3\"/>"), "d22_v = -3 is negative damping");
  EXPECT_HAS(with("<numeric name=\"flotilla/hull/skiff/d33_r\" data=\"-3\"/>"), "d33_r = -3 is negative damping");
  error = with("<numeric name=\"flotilla/hull/skiff/d11_uu\" data=\"1 2\"/>");
  EXPECT_HAS(error, "custom numeric 'flotilla/hull/skiff/d11_uu': data=\"1 2\" has 2 numbers, needs 1");
  EXPECT_HAS(error, "surge u^3 damping");
  error = with("<numeric name=\"flotilla/hull/skiff/d11_uuu\" data=\"1\"/>");
  EXPECT_HAS(error, "'d11_uuu' is not a hull parameter");
  EXPECT_HAS(error, "did you mean 'flotilla/hull/skiff/d11_uu'?");
  EXPECT_HAS(with("<numeric name=\"flotilla/hull/skiff/d32\" data=\"1e300\"/>"), "holds 1e+300, out of range");
  // windage and wave gains are sizes
  for (const std::string name : {"A_Fw", "A_Lw", "L_oa", "c_x", "c_y", "c_n", "K_X", "K_Y", "K_N"}) {
    EXPECT_HAS(with("<numeric name=\"flotilla/hull/skiff/" + name + "\" data=\"-0.5\"/>"),
               "hull parameter " + name + " = -0.5 must be >= 0 (custom numeric 'flotilla/hull/skiff/" + name + "')");
  }
  EXPECT_HAS(with("<numeric name=\"flotilla/hull/skiff/A_Fw\" data=\"1 2\"/>"), "frontal projected area above water, m^2");
  EXPECT_HAS(with("<numeric name=\"flotilla/hull/skiff/K_x\" data=\"1\"/>"), "did you mean 'flotilla/hull/skiff/K_X'?");
  // optional parameters for a type that does not give the nine
  SceneParts parts;
  parts.defaults = Skiff().Defaults();
  parts.extra_custom = "<numeric name=\"flotilla/hull/skiff/d32\" data=\"1\"/>";
  EXPECT_HAS(LoadError(parts), "custom numeric 'flotilla/hull/skiff/d32': vessel type 'skiff' has optional hull parameters but "
                               "not the nine");
}

TEST(NamedHullErrors, NotOneNumber) {
  std::string path;
  const std::string error = LoadError(Skiff().Set("d11", "75 105").Parts(), &path);
  EXPECT_HAS(error, path);
  EXPECT_HAS(error, "custom numeric 'flotilla/hull/skiff/d11': data=\"75 105\" has 2 numbers, needs 1");
  EXPECT_HAS(error, "surge damping, kg/s");
  EXPECT_HAS(LoadError(Skiff().Set("m11", "nan").Parts()), "numeric 'flotilla/hull/skiff/m11' attribute data=\"nan\"");
  EXPECT_HAS(LoadError(Skiff().Set("m11", "1e300").Parts()), "custom numeric 'flotilla/hull/skiff/m11': data=\"1e+300\" holds 1e+300, out of range");
}

TEST(NamedHullErrors, UnknownTypeSuggestsTheClass) {
  SceneParts parts;
  parts.extra_custom = "<numeric name=\"flotilla/hull/paper_uvs/m11\" data=\"220\"/>";
  std::string path;
  const std::string error = LoadError(parts, &path);
  EXPECT_HAS(error, path);
  EXPECT_HAS(error, "custom numeric 'flotilla/hull/paper_uvs/m11': is for vessel type 'paper_uvs', but no default class");
  EXPECT_HAS(error, "did you mean 'paper_usv'?");
  parts.extra_custom = "<numeric name=\"flotilla/hull/m11\" data=\"220\"/>";
  EXPECT_HAS(LoadError(parts), "custom numeric 'flotilla/hull/m11': is not of the form 'flotilla/hull/<vessel type>/<parameter>'");
}

TEST(NamedHullErrors, MisspeltKeyOrElement) {
  SceneParts parts;
  parts.extra_custom = "<numeric name=\"flotilla/hul/paper_usv/m11\" data=\"220\"/>";
  EXPECT_HAS(LoadError(parts), "custom numeric 'flotilla/hul/paper_usv/m11': is not a key of Flotilla's (did you mean "
                               "'flotilla/hull/paper_usv/m11'?)");
  parts.extra_custom = "<text name=\"flotilla/hull/paper_usv\" data=\"m11=220\"/>";
  EXPECT_HAS(LoadError(parts), "custom text 'flotilla/hull/paper_usv': must be a <numeric>");
}

TEST(NamedHullErrors, AClassWithBothForms) {
  Skiff skiff;
  skiff.geom = "user=\"220 295 745 3 75 105 50 -25 1.4\"";
  std::string path;
  const std::string error = LoadError(skiff.Parts(), &path);
  EXPECT_HAS(error, path);
  EXPECT_HAS(error, "default class 'skiff': gives its geom user=\"220 295 745 3 75 105 50 -25 1.4\" and also a hull by name");
  EXPECT_HAS(error, "custom numeric 'flotilla/hull/skiff/");
}

TEST(NamedHullErrors, PhysicalChecksNameTheNumeric) {
  std::string path;
  std::string error = LoadError(Skiff().Set("d11", "-75").Parts(), &path);
  EXPECT_HAS(error, path);
  EXPECT_HAS(error, "vessel 'usv3': hull parameter d11 = -75 is negative damping (custom numeric 'flotilla/hull/skiff/d11')");
  error = LoadError(Skiff().Set("m23", "600").Parts());
  EXPECT_HAS(error, "m23 = 600 makes M not positive definite");
  EXPECT_HAS(error, "custom numeric 'flotilla/hull/skiff/m23'");
  // a type no body uses is only checked for its names: its physics are a vessel's
  EXPECT_EQ(LoadError(Skiff().Set("d11", "-75").Parts("paper_usv")), "");
}

// every scene shipped in scenes/ loads and is rigid
TEST(ShippedScenes, AllLoadAndAreRigid) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::SourceDir() + "/scenes")) {
    if (entry.path().extension() != ".xml") continue;
    SCOPED_TRACE(entry.path().string());
    const Scene scene = Scene::Load(entry.path().string());
    EXPECT_TRUE(scene.formation().Rigidity().rigid);
    ++count;
  }
  EXPECT_GE(count, 4);
}

}  // namespace
}  // namespace flotilla
