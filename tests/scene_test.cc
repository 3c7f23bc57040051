// Scene loading: the paper scene, and one test per validation error, each naming the element.
#include "flotilla/scene.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "check.h"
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

  std::string Xml() const {
    std::string bodies = VesselBody("usv1", "paper_usv", 3.6, 5, 0) + VesselBody("usv2", "paper_usv", 3.6, 10, 0) +
                         VesselBody("usv3", "paper_usv", -2, 9, 0) + VesselBody("usv4", "paper_usv", -2, 4, 0) +
                         extra_bodies;
    std::string motors =
        VesselMotors("usv1") + VesselMotors("usv2") + VesselMotors("usv3") + VesselMotors("usv4") + extra_motors;
    return SceneXml(bodies, motors, leaders + v0 + gains + triangles + extra_custom);
  }
};

// loads and returns the error message ("" when it loaded)
std::string LoadError(const SceneParts& parts, std::string* path_out = nullptr) {
  const std::string path = WriteTempXml(parts.Xml());
  if (path_out) *path_out = path;
  try {
    Scene::Load(path);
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
  const nlohmann::json report_json = CheckReport(scene);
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
