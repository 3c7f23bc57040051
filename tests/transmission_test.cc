// ChainTransmission, the engine's mj_transmission for joint and site motors: bit for bit MuJoCo's
// moments and lengths at random states, on the shipped scenes' models, the vessel engine's own,
// and a chain of bodies with offset, rotated sites and mixed gears.
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "fleet_simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

using testing::DataPtr;
using testing::LoadXml;

// the number of states at which both agree bit for bit (all of them, or the first that differs)
int AgreeingStates(const mjModel* m, int states) {
  EXPECT_TRUE(internal::HasChainTransmission(m));
  DataPtr a(mj_makeData(m)), b(mj_makeData(m));
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> q(-4, 4);
  for (int n = 0; n < states; ++n) {
    for (int i = 0; i < m->nq; ++i) a->qpos[i] = q(random);
    mj_normalizeQuat(m, a->qpos);
    mj_kinematics(m, a.get());
    mj_comPos(m, a.get());
    mj_copyData(b.get(), m, a.get());
    mj_transmission(m, a.get());
    internal::ChainTransmission(m, b.get());
    const size_t moments = sizeof(mjtNum) * static_cast<size_t>(m->nu * m->nv);
    if (std::memcmp(a->actuator_moment, b->actuator_moment, moments) != 0 ||
        std::memcmp(a->actuator_length, b->actuator_length, sizeof(mjtNum) * static_cast<size_t>(m->nu)) != 0) {
      return n;
    }
  }
  return states;
}

TEST(ChainTransmission, IsMujocosOnEveryShippedScene) {
  for (const char* name : {"paper_four_usv.xml", "heterogeneous_six.xml", "otter_four.xml", "cybership2_four.xml", "lattice_twelve.xml"}) {
    const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/" + name);
    EXPECT_EQ(AgreeingStates(scene.model(), 200), 200) << name;
  }
}

TEST(ChainTransmission, IsMujocosOnAChainWithOffsetRotatedSites) {
  const testing::ModelPtr m = LoadXml(
      "<mujoco><option gravity=\"0 0 0\"/><worldbody>"
      "<body name=\"a\" pos=\"1 2 0\" euler=\"0 0 30\"><joint type=\"slide\" axis=\"1 0 0\"/><joint type=\"slide\" axis=\"0 1 0\"/>"
      "<joint name=\"yaw\" type=\"hinge\" axis=\"0 0 1\"/><geom type=\"box\" size=\"1 0.5 0.2\" pos=\"0.3 0 0\"/>"
      "<site name=\"bow\" pos=\"0.8 0.1 0\" euler=\"0 0 15\"/>"
      "<body name=\"b\" pos=\"0.5 -0.2 0.1\"><joint name=\"arm\" type=\"hinge\" axis=\"0 1 0\"/><geom type=\"sphere\" size=\"0.2\"/>"
      "<body name=\"fixed\" pos=\"0.2 0 0\"><geom type=\"sphere\" size=\"0.1\"/><site name=\"tip\" pos=\"0.1 0.2 0.3\" euler=\"10 20 30\"/></body>"
      "</body></body>"
      "<body name=\"free\"><freejoint/><geom type=\"sphere\" size=\"0.3\"/><site name=\"free\" pos=\"0.1 0 0\"/></body>"
      "</worldbody><actuator>"
      "<motor site=\"bow\" gear=\"1 0 0 0 0 0\"/><motor site=\"bow\" gear=\"0.5 -2 0.3 0.1 0.2 3\"/>"
      "<motor site=\"tip\" gear=\"0 1 1 1 0 -1\"/><motor site=\"free\" gear=\"1 2 3 4 5 6\"/>"
      "<motor joint=\"yaw\" gear=\"2.5\"/><motor joint=\"arm\" gear=\"-1\"/>"
      "</actuator></mujoco>");
  ASSERT_TRUE(m);
  EXPECT_EQ(AgreeingStates(m.get(), 1000), 1000);
}

// what it does not do is left to mj_transmission
TEST(ChainTransmission, TakesOnlyJointAndSiteMotorsWithoutAReferenceSite) {
  const std::string bodies =
      "<worldbody><site name=\"ref\"/><body><joint name=\"j\" type=\"slide\" axis=\"1 0 0\"/><geom size=\"0.1\"/>"
      "<site name=\"s\" pos=\"0.1 0 0\"/></body><body><freejoint name=\"free\"/><geom size=\"0.1\"/></body></worldbody>";
  const testing::ModelPtr reference = LoadXml("<mujoco>" + bodies + "<actuator><motor site=\"s\" refsite=\"ref\" gear=\"1 0 0 0 0 0\"/></actuator></mujoco>");
  const testing::ModelPtr free = LoadXml("<mujoco>" + bodies + "<actuator><motor joint=\"free\"/></actuator></mujoco>");
  const testing::ModelPtr tendon = LoadXml("<mujoco>" + bodies +
                                           "<tendon><fixed name=\"t\"><joint joint=\"j\" coef=\"1\"/></fixed></tendon>"
                                           "<actuator><motor tendon=\"t\"/></actuator></mujoco>");
  const testing::ModelPtr plain = LoadXml("<mujoco>" + bodies + "<actuator><motor joint=\"j\"/><motor site=\"s\"/></actuator></mujoco>");
  ASSERT_TRUE(reference && free && tendon && plain);
  EXPECT_FALSE(internal::HasChainTransmission(reference.get()));
  EXPECT_FALSE(internal::HasChainTransmission(free.get()));
  EXPECT_FALSE(internal::HasChainTransmission(tendon.get()));
  EXPECT_TRUE(internal::HasChainTransmission(plain.get()));
}

}  // namespace
}  // namespace flotilla
