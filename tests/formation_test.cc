// Triangular angle rigidity against the paper's printed numbers, invariances and random frameworks.
#include "flotilla/formation.h"

#include <gtest/gtest.h>

#include <random>

namespace flotilla {
namespace {

constexpr double kPi = M_PI;

// the paper's triangles with agents 1..4 as indices 0..3 (errata 1: Δ214 and Δ243)
std::vector<Triangle> PaperTriangles() {
  Triangle t214{1, 0, 3, kPi / 4, kPi / 2, kPi / 4, "214"};
  Triangle t243{1, 3, 2, kPi / 4, kPi / 4, kPi / 2, "243"};
  return {t214, t243};
}

// desired shape of the paper's Fig. 2: 4 at the origin, 1 right, 3 up, 2 up-right
Eigen::VectorXd PaperShape() {
  Eigen::VectorXd h(8);
  h << 1.5, 0, 1.5, 1.5, 0, 1.5, 0, 0;
  return h;
}

void ExpectMatrix(const Eigen::Matrix2d& actual, double a, double b, double c, double d) {
  Eigen::Matrix2d expected;
  expected << a, b, c, d;
  EXPECT_LT((actual - expected).cwiseAbs().maxCoeff(), 1e-4) << actual;
}

TEST(PaperMatrices, Triangle214) {
  const TriangleBlocks b = BlocksOf(PaperTriangles()[0]);
  ExpectMatrix(b.A_j, 0.7071, 0.7071, -0.7071, 0.7071);  // A_1
  ExpectMatrix(b.A_i, 0, -0.7071, 0.7071, 0);            // A_2
  ExpectMatrix(b.A_k, -0.7071, 0, 0, -0.7071);           // A_4
}

TEST(PaperMatrices, Triangle243) {
  const TriangleBlocks b = BlocksOf(PaperTriangles()[1]);
  ExpectMatrix(b.A_i, 0.5, -0.5, 0.5, 0.5);  // A_2
  ExpectMatrix(b.A_j, 0.5, 0.5, -0.5, 0.5);  // A_4
  ExpectMatrix(b.A_k, -1, 0, 0, -1);         // A_3
}

TEST(Angles, PaperDefinitionReproducesTheGivenAngles) {
  const Eigen::VectorXd h = PaperShape();
  const Triangle t = TriangleFromShape(1, 0, 3, h);
  EXPECT_NEAR(t.angle_i, kPi / 4, 1e-12);  // α_421
  EXPECT_NEAR(t.angle_j, kPi / 2, 1e-12);  // α_214
  EXPECT_NEAR(t.angle_k, kPi / 4, 1e-12);
  // the listed set's (1,2,4) measures 315 deg under the paper's definition (errata 1)
  EXPECT_NEAR(AngleAt(h.segment<2>(0), h.segment<2>(2), h.segment<2>(6)), 7 * kPi / 4, 1e-12);
  // counter-clockwise order is reported
  EXPECT_NE(TriangleProblem(TriangleFromShape(1, 3, 0, h)), "");
  EXPECT_EQ(TriangleProblem(t), "");
}

TEST(Constraint, VanishesOnShapeAndUnderSimilarity) {
  const Formation f(4, {0, 1}, PaperTriangles());
  const Eigen::VectorXd h = PaperShape();
  EXPECT_LT((f.RigidityMatrix() * h).norm(), 1e-12);
  Eigen::Matrix2d R;
  R << std::cos(0.7), -std::sin(0.7), std::sin(0.7), std::cos(0.7);
  Eigen::VectorXd moved(8), rotated_only(8), translated(8), scaled(8);
  for (int a = 0; a < 4; ++a) {
    moved.segment<2>(2 * a) = 2.5 * R * h.segment<2>(2 * a) + Vec2(3, -4);
    translated.segment<2>(2 * a) = Vec2(3, -4);
    rotated_only.segment<2>(2 * a) = Vec2(-h(2 * a + 1), h(2 * a));  // J (h - 0)
    scaled.segment<2>(2 * a) = h.segment<2>(2 * a);
  }
  EXPECT_LT((f.RigidityMatrix() * moved).norm(), 1e-12);
  // translation, rotation and scaling directions lie in the null space of R_A
  EXPECT_LT((f.RigidityMatrix() * translated).norm(), 1e-12);
  EXPECT_LT((f.RigidityMatrix() * rotated_only).norm(), 1e-12);
  EXPECT_LT((f.RigidityMatrix() * scaled).norm(), 1e-12);
  // but a generic perturbation does not
  Eigen::VectorXd bent = h;
  bent(4) += 0.1;
  EXPECT_GT((f.RigidityMatrix() * bent).norm(), 1e-3);
}

TEST(ShapeError, ZeroOnTheShapeUnderSimilarityAndNotOnAMirrorOrABend) {
  const Formation f(4, {0, 1}, PaperTriangles());
  const Eigen::VectorXd h = PaperShape();
  EXPECT_LT(f.ShapeError(h), 1e-12);
  Eigen::Matrix2d R;
  R << std::cos(2.9), -std::sin(2.9), std::sin(2.9), std::cos(2.9);
  Eigen::VectorXd moved(8), mirrored(8);
  for (int a = 0; a < 4; ++a) {
    moved.segment<2>(2 * a) = 0.3 * R * h.segment<2>(2 * a) + Vec2(1e3, -40);
    mirrored.segment<2>(2 * a) = Vec2(-h(2 * a), h(2 * a + 1));
  }
  EXPECT_LT(f.ShapeError(moved), 1e-9);
  EXPECT_GT(f.ShapeError(mirrored), 1.0);  // the same unsigned angles, the other orientation
  // agent 3 (index 2) 0.1 m up: Δ243's right angle at 3 opens by atan(0.1/1.5) at vertex 2's side
  Eigen::VectorXd bent = h;
  bent(5) += 0.1;
  EXPECT_NEAR(f.ShapeError(bent), std::atan(0.1 / 1.5), 1e-12);
}

TEST(PaperFormation, RigidWithPositiveDefiniteLffAndFollowersMoveAtV0) {
  const Formation f(4, {0, 1}, PaperTriangles());
  const RigidityReport report = f.Rigidity();
  EXPECT_EQ(report.rank, 4);
  EXPECT_EQ(report.expected_rank, 4);
  EXPECT_TRUE(report.rigid);
  EXPECT_TRUE(report.lff_positive_definite);
  EXPECT_GT(report.lff_eigenvalues.minCoeff(), 0.01);
  // h^F* from the leaders: the printed shape translated to h1 = (5,5), h2 = (5,10), scaled
  Eigen::VectorXd leaders(4);
  leaders << 5, 5, 5, 10;
  const Eigen::VectorXd followers = f.DesiredFollowers(leaders);
  EXPECT_NEAR(followers(0), 0, 1e-9);   // h3
  EXPECT_NEAR(followers(1), 10, 1e-9);
  EXPECT_NEAR(followers(2), 0, 1e-9);   // h4
  EXPECT_NEAR(followers(3), 5, 1e-9);
  // desired follower velocities for leaders at v0
  Eigen::VectorXd v0(4);
  v0 << 0.4, 0.1, 0.4, 0.1;
  const Eigen::VectorXd vf = f.DesiredFollowers(v0);
  for (int a = 0; a < 2; ++a) {
    EXPECT_NEAR(vf(2 * a), 0.4, 1e-12);
    EXPECT_NEAR(vf(2 * a + 1), 0.1, 1e-12);
  }
}

TEST(Gradient, DistributedSumEqualsLaplacianRow) {
  const Formation f(4, {0, 1}, PaperTriangles());
  Eigen::VectorXd x(8);
  x << 0.3, -1.2, 2.0, 0.7, -0.4, 1.9, 0.8, 0.1;
  const Eigen::VectorXd Lx = f.Laplacian() * x;
  for (int a = 0; a < 4; ++a) {
    const Vec2 g = f.Gradient(a, [&](int b) { return Vec2(x.segment<2>(2 * b) - x.segment<2>(2 * a)); });
    EXPECT_LT((g - Lx.segment<2>(2 * a)).norm(), 1e-12);
    // the precomputed form the controllers use, on relative vectors in neighbour order
    std::vector<Vec2> relative;
    for (int b : f.NeighboursOf(a)) relative.push_back(x.segment<2>(2 * b) - x.segment<2>(2 * a));
    EXPECT_LT((f.LocalGradientOf(a)(relative) - Lx.segment<2>(2 * a)).norm(), 1e-12);
  }
}

// a random 2-tree: each new agent closes a triangle on an existing edge, listed clockwise
struct RandomFramework {
  Eigen::VectorXd h;
  std::vector<Triangle> triangles;
};

RandomFramework MakeRandom(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> coordinate(-20, 20);
  RandomFramework rf;
  rf.h.resize(2 * n);
  for (int a = 0; a < 2 * n; ++a) rf.h(a) = coordinate(rng);
  std::vector<std::pair<int, int>> edges = {{0, 1}};
  auto add = [&](int a, int b, int c) {
    const Vec2 ab = rf.h.segment<2>(2 * b) - rf.h.segment<2>(2 * a);
    const Vec2 ac = rf.h.segment<2>(2 * c) - rf.h.segment<2>(2 * a);
    if (ab.x() * ac.y() - ab.y() * ac.x() > 0) std::swap(b, c);  // clockwise
    rf.triangles.push_back(TriangleFromShape(a, b, c, rf.h));
  };
  for (int c = 2; c < n; ++c) {
    const auto [a, b] = edges[std::uniform_int_distribution<size_t>(0, edges.size() - 1)(rng)];
    add(a, b, c);
    edges.push_back({a, c});
    edges.push_back({b, c});
  }
  return rf;
}

TEST(RandomFrameworks, TwoTreesAreRigidAndLosingATriangleIsNot) {
  std::mt19937 rng(20261213);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 5 + trial % 46;  // 5 .. 50 agents
    RandomFramework rf = MakeRandom(n, rng);
    const Formation f(n, {0, 1}, rf.triangles);
    const RigidityReport report = f.Rigidity();
    ASSERT_EQ(report.rank, 2 * n - 4) << "n = " << n;
    ASSERT_TRUE(report.lff_positive_definite) << "n = " << n;
    // the desired followers reproduce the shape from the two leaders
    const Eigen::VectorXd desired = f.DesiredConfiguration(rf.h);
    ASSERT_LT((desired - rf.h).cwiseAbs().maxCoeff(), 1e-6 * (1 + rf.h.cwiseAbs().maxCoeff())) << "n = " << n;

    // drop the triangle that created the last follower: it now depends on nothing
    std::vector<Triangle> fewer = rf.triangles;
    fewer.pop_back();
    const Formation broken(n, {0, 1}, fewer);
    const RigidityReport lost = broken.Rigidity();
    EXPECT_FALSE(lost.rigid) << "n = " << n;
    EXPECT_LT(lost.rank, 2 * n - 4);
    EXPECT_FALSE(lost.lff_positive_definite);
  }
}

}  // namespace
}  // namespace flotilla
