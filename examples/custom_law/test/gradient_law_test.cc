// The gradient law, loaded from its library as Flotilla loads it.
#include <flotilla/law_library.h>
#include <flotilla/law_registry.h>
#include <gtest/gtest.h>

namespace {

using flotilla::Vec2;

class GradientLawTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(flotilla::LoadLawLibrary(GRADIENT_LAW_LIBRARY), std::vector<std::string>{"gradient"});
    law_ = flotilla::FindLaw("gradient");
    ASSERT_NE(law_, nullptr);
    // leaders 0 and 1, follower 2: one triangle, clockwise, of this nominal shape
    shape_ = Eigen::VectorXd(6);
    shape_ << 0, 0, 0, -10, -10, -5;
    formation_ = std::make_unique<flotilla::Formation>(
        3, std::vector<int>{0, 1}, std::vector<flotilla::Triangle>{flotilla::TriangleFromShape(2, 0, 1, shape_)});
    hull_.m11 = 220, hull_.m22 = 295, hull_.m33 = 745, hull_.m23 = 3;
    hull_.d11 = 75, hull_.d22 = 105, hull_.d33 = 50, hull_.d23 = -25, hull_.l = 1.4;
  }

  // the follower at rest, heading 0, with its hand point at shape + offset
  flotilla::FollowerObservation At(const Vec2& offset, const Vec2& velocity = Vec2::Zero()) const {
    flotilla::FollowerObservation obs;
    obs.own = flotilla::OwnState(0, velocity.x(), velocity.y(), 0);
    for (int b : formation_->NeighboursOf(2)) {
      obs.relative_position.push_back(shape_.segment<2>(2 * b) - shape_.segment<2>(4) - offset);
      obs.relative_velocity.push_back(-velocity);
    }
    return obs;
  }

  std::unique_ptr<flotilla::FollowerController> Make(const flotilla::LawGains& gains) const {
    return law_->make(flotilla::LawContext{*formation_, 2, hull_, gains, flotilla::SwitchingFunction{}});
  }

  const flotilla::LawDefinition* law_ = nullptr;
  Eigen::VectorXd shape_;
  std::unique_ptr<flotilla::Formation> formation_;
  flotilla::HullParameters hull_;
};

TEST_F(GradientLawTest, DeclaresItsGainsStateAndMeasurements) {
  EXPECT_EQ(law_->gains, (std::vector<std::string>{"k_P", "k_D"}));
  EXPECT_EQ(law_->defaults, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(law_->check(flotilla::LawGains({"k_P", "k_D"}, {1, 2})), "");
  EXPECT_NE(law_->check(flotilla::LawGains({"k_P", "k_D"}, {-1, 2})).find("k_P"), std::string::npos);
  const auto law = Make(flotilla::LawGains(law_->gains, law_->defaults));
  EXPECT_EQ(law->state_size(), 0);
  EXPECT_TRUE(law->needs_relative_velocity());
}

TEST_F(GradientLawTest, HoldsTheShapeAndPullsTowardsIt) {
  const auto law = Make(flotilla::LawGains({"k_P", "k_D"}, {1, 2}));
  const flotilla::ControlInput still = law->Compute(At(Vec2::Zero()), nullptr, nullptr);
  EXPECT_NEAR(still.F, 0, 1e-12);
  EXPECT_NEAR(still.T, 0, 1e-12);
  // displaced ahead (along its surge axis): it is pushed back, harder with k_P
  const double F1 = law->Compute(At(Vec2(1, 0)), nullptr, nullptr).F;
  EXPECT_LT(F1, 0);
  const auto stiffer = Make(flotilla::LawGains({"k_P", "k_D"}, {3, 2}));
  EXPECT_NEAR(stiffer->Compute(At(Vec2(1, 0)), nullptr, nullptr).F, 3 * F1, 1e-9);
  // moving ahead of its neighbours at the shape: braked by the velocity gradient, not only by drag
  const double drag = 75 * 0.5;  // d11 u
  EXPECT_LT(law->Compute(At(Vec2::Zero(), Vec2(0.5, 0)), nullptr, nullptr).F, drag);
}

}  // namespace
