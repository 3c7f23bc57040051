// Large scenes compiled in parts (scene/split.h): the same scene as the whole file, clear errors,
// and 10,000-vessel fleets checked and run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../scene/split.h"
#include "flotilla/generate.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

std::string Generated(int n, const std::string& shape = "lattice", int leaders = 0) {
  GenerateOptions options;
  options.vessels = n;
  options.shape = shape;
  options.leaders = leaders;
  return GenerateScene(options);
}

// the same file, compiled whole: an empty <contact> section is something a part cannot take
std::string Whole(std::string xml) {
  xml.insert(xml.rfind("</mujoco>"), "<contact/>");
  return xml;
}

std::vector<std::vector<AgentSample>> Trace(const Scene& scene, int threads, int steps) {
  RunSettings settings = RunSettings::FromScene(scene);
  settings.threads = threads;
  auto sim = MakeSimulation(scene, settings);
  std::vector<std::vector<AgentSample>> trace;
  for (int k = 1; k <= steps; ++k) {
    sim->Step();
    if (k % 10 == 0) {
      trace.emplace_back();
      sim->Sample(&trace.back());
    }
  }
  return trace;
}

TEST(SplitScenes, LoadAndRunExactlyAsTheWholeFile) {
  const std::string xml = Generated(600, "random");
  const Scene split = Scene::Load(testing::WriteTempXml(xml));
  const Scene whole = Scene::Load(testing::WriteTempXml(Whole(xml)));
  ASSERT_TRUE(split.split());
  ASSERT_FALSE(whole.split());
  EXPECT_EQ(split.parts().size(), static_cast<size_t>((600 + Scene::kBodiesPerPart - 1) / Scene::kBodiesPerPart));
  ASSERT_EQ(split.vessels().size(), whole.vessels().size());
  for (size_t a = 0; a < whole.vessels().size(); ++a) {
    const VesselBinding &s = split.vessels()[a], &w = whole.vessels()[a];
    ASSERT_EQ(s.name, w.name);
    EXPECT_TRUE(s.hull.SameModel(w.hull)) << s.name;
    EXPECT_EQ(s.hull.l, w.hull.l);
    EXPECT_EQ(s.rigid_mass, w.rigid_mass);
    EXPECT_EQ(s.rigid_inertia_z, w.rigid_inertia_z);
    EXPECT_EQ(s.yaw0, w.yaw0);
    EXPECT_EQ(s.disturbance.u.constant, w.disturbance.u.constant);
    ASSERT_EQ(s.disturbance.r.sinusoids.size(), w.disturbance.r.sinusoids.size());
    if (!s.disturbance.r.sinusoids.empty()) {
      EXPECT_EQ(s.disturbance.r.sinusoids[0].amplitude, w.disturbance.r.sinusoids[0].amplitude);
    }
    const Agent &sa = split.agents()[a], &wa = whole.agents()[a];
    EXPECT_EQ(sa.role, wa.role);
    EXPECT_EQ(sa.initial.x, wa.initial.x);
    EXPECT_EQ(sa.initial.y, wa.initial.y);
    EXPECT_EQ(sa.initial.psi, wa.initial.psi);
    // each part is a model of its own vessels: the ids are the part's
    const mjModel* part = split.part_model(a);
    EXPECT_EQ(std::string(mj_id2name(part, mjOBJ_BODY, s.body)), s.name);
    EXPECT_EQ(part->body_mass[s.body], whole.model()->body_mass[w.body]);
  }
  ASSERT_EQ(split.formation().triangles().size(), whole.formation().triangles().size());
  for (size_t t = 0; t < whole.formation().triangles().size(); ++t) {
    const Triangle &s = split.formation().triangles()[t], &w = whole.formation().triangles()[t];
    EXPECT_EQ(s.name, w.name);
    EXPECT_TRUE(s.i == w.i && s.j == w.j && s.k == w.k) << s.name;
    EXPECT_EQ(s.angle_i, w.angle_i);
  }
  EXPECT_EQ(split.DesiredAtStart(), whole.DesiredAtStart());
  EXPECT_EQ(split.duration(), whole.duration());
  EXPECT_EQ(split.law(), whole.law());

  // the same numbers step for step, on any thread count
  const auto a = Trace(split, 2, 30), b = Trace(whole, 1, 30);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    for (size_t i = 0; i < a[k].size(); ++i) {
      ASSERT_EQ(a[k][i].motion.x, b[k][i].motion.x) << "sample " << k << " agent " << i;
      ASSERT_EQ(a[k][i].motion.r, b[k][i].motion.r);
      ASSERT_EQ(a[k][i].input.F, b[k][i].input.F);
    }
  }

  // the whole model on demand, with the same bodies and motors as the file's
  const mjModel* m = split.model();
  EXPECT_EQ(m->nbody, whole.model()->nbody);
  EXPECT_EQ(m->nu, whole.model()->nu);
  for (size_t i : {size_t{0}, size_t{317}, size_t{599}}) {
    EXPECT_EQ(split.model_body(i), whole.model_body(i));
    EXPECT_EQ(split.motor_F(i), whole.motor_F(i));
    EXPECT_EQ(split.motor_T(i), whole.motor_T(i));
  }
}

TEST(SplitScenes, TheCustomSectionReadFromTheFileIsWhatMujocoCompiles) {
  // includes (the vessel type's hull), padded numerics, texts and tuples
  std::string xml = Generated(600);
  xml.insert(xml.find("<custom>") + 8, "<numeric name=\"mine/padded\" size=\"4\" data=\"1 2\"/><text name=\"mine/words\" data=\"a b\"/>");
  const std::string path = testing::WriteTempXml(xml);
  const auto split = internal::Split(xml, std::filesystem::path(path).parent_path().string(), Scene::kSplitAbove,
                                     Scene::kBodiesPerPart);
  ASSERT_TRUE(split.has_value());
  std::string error;
  const testing::ModelPtr m = testing::LoadXml(Whole(xml), &error);
  ASSERT_TRUE(m) << error;
  const internal::CustomSection compiled = internal::CustomOfModel(m.get());
  // each kind in the same order
  for (auto kind : {internal::CustomElement::kNumeric, internal::CustomElement::kText, internal::CustomElement::kTuple}) {
    std::vector<const internal::CustomElement*> a, b;
    for (const auto& e : split->custom) if (e.kind == kind) a.push_back(&e);
    for (const auto& e : compiled) if (e.kind == kind) b.push_back(&e);
    ASSERT_EQ(a.size(), b.size()) << "kind " << kind;
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i]->name, b[i]->name);
      ASSERT_EQ(a[i]->numbers, b[i]->numbers) << a[i]->name;
      ASSERT_EQ(a[i]->text, b[i]->text) << a[i]->name;
      ASSERT_EQ(a[i]->items.size(), b[i]->items.size()) << a[i]->name;
      for (size_t k = 0; k < a[i]->items.size(); ++k) {
        EXPECT_EQ(a[i]->items[k].objtype, b[i]->items[k].objtype);
        EXPECT_EQ(a[i]->items[k].objname, b[i]->items[k].objname);
        EXPECT_EQ(a[i]->items[k].prm, b[i]->items[k].prm);
      }
    }
  }
}

TEST(SplitScenes, WhatAPartCouldNotCompileAsTheWholeFileGoesToMujocoWhole) {
  const std::string xml = Generated(600);
  const std::string dir = std::filesystem::path(testing::WriteTempXml(xml)).parent_path().string();
  auto split = [&](const std::string& text) { return internal::Split(text, dir, Scene::kSplitAbove, Scene::kBodiesPerPart); };
  auto with = [&](const std::string& before, const std::string& insert) {
    std::string text = xml;
    text.insert(text.find(before), insert);
    return text;
  };
  ASSERT_TRUE(split(xml).has_value());
  EXPECT_EQ(split(xml)->bodies, 600);
  // each part would be scaled to the whole fleet's mass
  EXPECT_FALSE(split(with("<worldbody>", "<compiler settotalmass=\"6000\"/>")).has_value());
  // a camera aimed at a body of one part
  EXPECT_FALSE(split(with("<light", "<camera mode=\"targetbody\" target=\"v1\"/>")).has_value());
  // includes inside sections, attributes of the world
  EXPECT_FALSE(split(with("<motor", "<include file=\"x.xml\"/>")).has_value());
  std::string world = xml;
  world.replace(world.find("<worldbody>"), 11, "<worldbody name=\"w\">");
  EXPECT_FALSE(split(world).has_value());
  // a tuple of other objects than bodies: only MuJoCo resolves them
  EXPECT_FALSE(split(with("</custom>", "<tuple name=\"mine\"><element objtype=\"site\" objname=\"v1\"/></tuple>")).has_value());
  // what MuJoCo refuses is refused
  auto refusal = [&](const std::string& text) {
    try {
      split(text);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal(with("</custom>", "<tuple name=\"mine\"><element objtype=\"body\" objname=\"nope\"/></tuple>")),
            "custom tuple 'mine': element 'nope': no body has that name");
  EXPECT_EQ(refusal(with("</custom>", "<tuple name=\"mine\"><element objtype=\"body\" objname=\"v1\" prm=\"45 45\"/></tuple>")),
            "custom tuple 'mine': element prm=\"45 45\" has too much data");
  EXPECT_EQ(refusal(with("</custom>", "<numeric name=\"mine\" size=\"2000000000\"/>")),
            "custom numeric 'mine': size=\"2000000000\" does not hold its data");
}

TEST(SplitScenes, ValuesGivenForTheFileReachTheParts) {
  const std::string path = testing::WriteTempXml(Generated(600));
  CustomValues values;
  values["v599/initial_offset"] = CustomValue{false, {1.5, -2, 0}, ""};
  values["v600/w_u"] = CustomValue{false, {7}, ""};
  values["flotilla/duration"] = CustomValue{false, {3}, ""};
  const Scene base = Scene::Load(path), changed = Scene::Load(path, values);
  ASSERT_TRUE(changed.split());
  EXPECT_EQ(changed.duration(), 3);
  EXPECT_EQ(changed.agents()[598].initial.x, base.agents()[598].initial.x + 1.5);
  EXPECT_EQ(changed.vessels()[599].disturbance.u.constant, 7);
  EXPECT_TRUE(changed.vessels()[599].disturbance.u.sinusoids.empty());
}

TEST(SplitScenes, ErrorsNameTheFileTheElementAndThePart) {
  auto load_error = [](const std::string& xml) {
    try {
      Scene::Load(testing::WriteTempXml(xml));
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  const std::string xml = Generated(600);
  // MuJoCo's own message, and which part it was in
  std::string bad = xml;
  const size_t body = bad.find("<body name=\"v300\"");
  bad.insert(bad.find("<geom", body) + 5, " type=\"nonsense\"");
  std::string what = load_error(bad);
  EXPECT_NE(what.find("scenes/model_"), std::string::npos) << what;
  EXPECT_NE(what.find("nonsense"), std::string::npos) << what;
  EXPECT_NE(what.find("part 5"), std::string::npos) << what;
  // a triangle naming no body: the custom section is Flotilla's to read
  bad = xml;
  bad.replace(bad.find("objname=\"v17\""), 13, "objname=\"v9999\"");
  what = load_error(bad);
  EXPECT_NE(what.find("'v9999' is not a vessel of this scene (no body has that name)"), std::string::npos) << what;
  // a body name used twice across parts: the whole file goes to MuJoCo, which refuses it
  bad = xml;
  bad.replace(bad.find("<body name=\"v500\""), 17, "<body name=\"v100\"");
  what = load_error(bad);
  EXPECT_NE(what.find("repeated name"), std::string::npos) << what;
  // a motor's name used twice, in two parts
  bad = xml;
  bad.replace(bad.find("<motor name=\"v500/F\""), 20, "<motor name=\"v100/F\"");
  what = load_error(bad);
  EXPECT_NE(what.find("repeated name"), std::string::npos) << what;
  // a setting given twice: the whole file goes to MuJoCo, which refuses it
  bad = xml;
  bad.insert(bad.find("<custom>") + 8, "<numeric name=\"flotilla/duration\" data=\"5\"/>");
  what = load_error(bad);
  EXPECT_NE(what.find("repeated name"), std::string::npos) << what;
  // a numeric that MuJoCo would refuse
  bad = xml;
  bad.insert(bad.find("<custom>") + 8, "<numeric name=\"mine/x\" data=\"1 two\"/>");
  what = load_error(bad);
  EXPECT_NE(what.find("custom numeric 'mine/x' data: 'two' is not a number"), std::string::npos) << what;
}

TEST(SplitScenes, AFleetTooLargeForOneModelIsRefusedWithItsSize) {
  const std::string path = testing::WriteTempXml(Generated(10000));
  const auto dir = std::filesystem::path(path).parent_path() / "single_10k";
  std::filesystem::remove_all(dir);
  const auto r = testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + path + " --engine single --duration 0.01 --out " +
                                   dir.string() + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("10000 vessels are too many for one MuJoCo model"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("GiB"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "trajectory.csv"));
}

TEST(SplitScenes, AFleetTooLargeForTheMachineIsRefusedBeforeMujocoAllocates) {
  const std::string path = testing::WriteTempXml(Generated(600));
  const auto r = testing::RunShell("FLOTILLA_MEMORY_LIMIT_MB=10 " + std::string(FLOTILLA_BINARY) + " check " + path + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("600 vessels need about 0.0168 GiB to load and run (30 kB each), more than the 0.00977 GiB "
                       "FLOTILLA_MEMORY_LIMIT_MB allows"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(testing::RunShell("FLOTILLA_MEMORY_LIMIT_MB=100 " + std::string(FLOTILLA_BINARY) + " check " + path).exit_code, 0);
}

TEST(Generate, TenThousandVesselsCheckAndRun) {
  const std::string path = testing::WriteTempXml(Generated(10000));
  auto r = testing::RunShell(std::string(FLOTILLA_BINARY) + " check --json " + path);
  ASSERT_EQ(r.exit_code, 0) << r.out.substr(0, 2000);
  EXPECT_NE(r.out.find("\"rank_method\": \"L_ff positive definite (sparse LDLT)\""), std::string::npos);
  EXPECT_NE(r.out.find("\"lff_positive_definite\": true"), std::string::npos);
  EXPECT_NE(r.out.find("\"rank\": null"), std::string::npos);  // 1,000 leaders: the rank is not implied
  EXPECT_NE(r.out.find("\"agents_count\": 10000"), std::string::npos);
  const auto dir = std::filesystem::path(path).parent_path() / "run_10k";
  std::filesystem::remove_all(dir);
  r = testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + path + " --duration 0.02 --threads 2 --no-plots --out " +
                        dir.string() + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out.substr(0, 2000);
  std::ifstream csv(dir / "trajectory.csv");
  long lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + 10000 * 2);  // the header, t = 0 and the end (the scene samples every 0.1 s)
  std::filesystem::remove_all(dir);
}

TEST(Rigidity, AboveTheRankTestLffDecidesAndTwoLeadersGiveTheRank) {
  // two leaders: L_ff > 0 is rank 2n - 4
  const Scene two = Scene::Load(testing::WriteTempXml(Generated(1100, "ring", 2)));
  RigidityReport report = two.formation().Rigidity();
  EXPECT_EQ(report.method, "L_ff positive definite (sparse LDLT)");
  EXPECT_TRUE(report.lff_positive_definite);
  EXPECT_EQ(report.rank, 2 * 1100 - 4);
  EXPECT_TRUE(report.rigid);
  // many leaders: L_ff > 0 and the rank unknown
  const Scene many = Scene::Load(testing::WriteTempXml(Generated(1100, "lattice")));
  report = many.formation().Rigidity();
  EXPECT_FALSE(report.rank_computed);
  EXPECT_EQ(report.rank, -1);
  EXPECT_TRUE(report.lff_positive_definite);
  // a follower left unpinned: every triangle of one follower dropped
  const int follower = two.formation().followers().back();
  std::vector<Triangle> triangles;
  for (const Triangle& t : two.formation().triangles()) {
    if (t.i != follower && t.j != follower && t.k != follower) triangles.push_back(t);
  }
  const Formation broken(1100, two.formation().leaders(), triangles);
  const RigidityReport lost = broken.Rigidity();
  EXPECT_FALSE(lost.lff_positive_definite);
  EXPECT_FALSE(lost.rigid);
}

}  // namespace
}  // namespace flotilla
