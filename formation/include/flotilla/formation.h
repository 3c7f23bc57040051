// Triangular angle rigidity (paper section II.B, errata 1): angles, the linear constraint
// f_i^{Δijk}(α, h) = A_i h_i + A_j h_j + A_k h_k, the rigidity matrix R_A, L = R_A^T R_A with its
// leader/follower partition, the desired followers h^F* = -L_ff^{-1} L_fl h^L, and the per-agent
// gradient F_i(α*, x). Eigen only; no MuJoCo.
#ifndef FLOTILLA_FORMATION_H_
#define FLOTILLA_FORMATION_H_

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <string>
#include <vector>

namespace flotilla {

using Vec2 = Eigen::Vector2d;

// The paper's angle α_kij in [0, 2π) at vertex i: rotate g_ik counter-clockwise onto g_ij.
double AngleAt(const Vec2& h_k, const Vec2& h_i, const Vec2& h_j);

// A triangle Δijk: vertices i, j, k (agent indices) and its interior angles at each of them,
// angle_i = α_kij, angle_j = α_ijk, angle_k = α_jki (radians). The paper's convention makes
// these interior angles only when (i, j, k) runs clockwise.
struct Triangle {
  int i = -1, j = -1, k = -1;
  double angle_i = 0, angle_j = 0, angle_k = 0;
  std::string name;  // for messages
};

// Empty when the angles are a proper triangle (each in (0, π), summing to π); otherwise why not.
// The tolerance (rad) is wide enough for angles measured on collinear coordinates (acos of 1 - ulp).
std::string TriangleProblem(const Triangle& t, double tolerance = 1e-6);

// Triangle with the angles of the nominal shape h (2n vector); angles may come out > π when the
// vertices run counter-clockwise, which TriangleProblem then reports.
Triangle TriangleFromShape(int i, int j, int k, const Eigen::VectorXd& h);
Triangle TriangleFromShape(int i, int j, int k, const Vec2& hi, const Vec2& hj, const Vec2& hk);

// The three 2x2 blocks of Δijk.
struct TriangleBlocks {
  Eigen::Matrix2d A_i, A_j, A_k;
};
TriangleBlocks BlocksOf(const Triangle& t);

// What the rank test found.
struct RigidityReport {
  int rank = 0;
  int expected_rank = 0;  // 2k - 4 for each part of k >= 3 agents (Formation::PartOf)
  double tolerance = 0;   // singular values below this count as zero
  // "singular values" (2n <= 600), "sparse QR" (2n <= Formation::kRankTestColumns) or, above,
  // "L_ff positive definite (sparse LDLT)": the rank then follows from it with two leaders and
  // is not computed with more (rank_computed false, rank -1, rigid false)
  std::string method;
  bool rank_computed = true;
  Eigen::VectorXd singular_values;  // when computed
  Eigen::VectorXd lff_eigenvalues;  // all of them up to 500 followers, else empty
  double lff_smallest_eigenvalue = 0;
  // false: inverse iteration stopped at 100 steps (close eigenvalues of a large fleet), and the
  // value is an upper bound (a Rayleigh quotient)
  bool lff_smallest_converged = true;
  bool rigid = false;            // rank == expected_rank, and every agent in a triangle
  bool lff_positive_definite = false;
};

// F_a(α*, x) for one agent, precomputed for its triangles: sum over them of
// (A_a^T A_x) (x_x - x_a) + (A_a^T A_y) (x_y - x_a), with the relative vectors given in the order
// of Formation::NeighboursOf(a). What the controllers evaluate at every step.
class LocalGradient {
 public:
  LocalGradient() = default;
  Vec2 operator()(const std::vector<Vec2>& relative) const {
    Vec2 g = Vec2::Zero();
    for (size_t s = 0; s < slots_.size(); ++s) g += slots_[s] * relative[s];
    return g;
  }
  // the same as a 2 x 2k matrix G on the k relative vectors stacked: F = G [x_1; ...; x_k]
  Eigen::MatrixXd Matrix(int slots) const {
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(2, 2 * slots);
    for (size_t s = 0; s < slots_.size(); ++s) G.block<2, 2>(0, 2 * static_cast<int>(s)) = slots_[s];
    return G;
  }

 private:
  friend class Formation;
  // one block per neighbour slot, its triangles' terms summed: half the products of a term each
  std::vector<Eigen::Matrix2d> slots_;
};

class Formation {
 public:
  // n agents, the indices of the leaders, and the triangles (each counted once). Throws
  // std::invalid_argument on an index out of range or a degenerate triangle.
  Formation(int n, std::vector<int> leaders, std::vector<Triangle> triangles);

  int agent_count() const { return n_; }
  const std::vector<int>& leaders() const { return leaders_; }
  const std::vector<int>& followers() const { return followers_; }
  const std::vector<Triangle>& triangles() const { return triangles_; }
  // triangles that contain agent a
  const std::vector<int>& TrianglesOf(int a) const { return triangles_of_[a]; }
  // agents sharing a triangle with a (a excluded)
  const std::vector<int>& NeighboursOf(int a) const { return neighbours_[a]; }
  // the parts that triangles join (an agent in none is a part of its own): each agent's, from 0
  // in the order of their first agents, and how many; R_A's rank is 2n - 4 per part when each is
  // angle rigid (formations side by side, each with its leaders)
  const std::vector<int>& PartOf() const { return part_of_; }
  int part_count() const { return parts_; }

  // R_A (2q x 2n), one 2-row block per triangle, columns in agent order; sparse, as each row
  // block touches three agents.
  const Eigen::SparseMatrix<double>& RigidityMatrix() const { return R_; }
  // L = R_A^T R_A, and its blocks with leaders and followers in leaders()/followers() order.
  const Eigen::SparseMatrix<double>& Laplacian() const { return L_; }
  Eigen::MatrixXd Lff() const { return Eigen::MatrixXd(lff_); }
  Eigen::MatrixXd Lfl() const { return Eigen::MatrixXd(lfl_); }

  // Rank of R_A: singular values (tolerance relative_tolerance * max(2q, 2n) * sigma_max) up to
  // 2n = 600, then a sparse rank-revealing QR with the same relative threshold up to
  // kRankTestColumns (1,000 vessels, about a second; 3,000 took 50 s), above that only L_ff's
  // positive definiteness (see RigidityReport::method).
  // `estimate_smallest` false: above 1000 follower coordinates L_ff's smallest eigenvalue is left
  // NaN (its inverse iteration is most of a large fleet's load); EstimateSmallestLffEigenvalue
  // adds it later
  RigidityReport Rigidity(double relative_tolerance = 1e-10, bool estimate_smallest = true) const;
  void EstimateSmallestLffEigenvalue(RigidityReport* report) const;
  static constexpr int kRankTestColumns = 2000;

  // Desired follower hand points (in followers() order) for the leaders' hand points (in
  // leaders() order), solving L_ff x = -L_fl h^L. Requires L_ff positive definite.
  Eigen::VectorXd DesiredFollowers(const Eigen::VectorXd& leader_points) const;
  // The whole desired configuration (agent order) for the leader hand points in a full h.
  Eigen::VectorXd DesiredConfiguration(const Eigen::VectorXd& h) const;

  // The shape error of h (2n): over every triangle and vertex, the largest difference between
  // the achieved and the desired interior angle (rad, oriented as the constraints are). Blind to
  // translation, rotation and scale, so it measures a moving formation's shape.
  double ShapeError(const Eigen::VectorXd& h) const;

  // F_a(α*, x) = sum over the triangles containing a of A_a^T f(α*, x): what agent a computes
  // from relative quantities x_b - x_a of its neighbours. Distributed: O(its triangles).
  // `relative(b)` returns x_b - x_a for b in NeighboursOf(a).
  template <typename Relative>
  Vec2 Gradient(int a, const Relative& relative) const;
  LocalGradient LocalGradientOf(int a) const;

 private:
  int n_;
  std::vector<int> leaders_, followers_;
  std::vector<Triangle> triangles_;
  std::vector<TriangleBlocks> blocks_;
  std::vector<std::vector<int>> triangles_of_, neighbours_;
  std::vector<int> part_of_;
  int parts_ = 0;
  Eigen::SparseMatrix<double> R_, L_, lff_, lfl_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> lff_ldlt_;
};

template <typename Relative>
Vec2 Formation::Gradient(int a, const Relative& relative) const {
  Vec2 gradient = Vec2::Zero();
  for (int t : triangles_of_[a]) {
    const Triangle& tri = triangles_[t];
    const TriangleBlocks& b = blocks_[t];
    // A_i + A_j + A_k = 0, so f is a function of displacements from agent a
    const Vec2 xi = tri.i == a ? Vec2::Zero() : Vec2(relative(tri.i));
    const Vec2 xj = tri.j == a ? Vec2::Zero() : Vec2(relative(tri.j));
    const Vec2 xk = tri.k == a ? Vec2::Zero() : Vec2(relative(tri.k));
    const Vec2 f = b.A_i * xi + b.A_j * xj + b.A_k * xk;
    const Eigen::Matrix2d& own = tri.i == a ? b.A_i : (tri.j == a ? b.A_j : b.A_k);
    gradient += own.transpose() * f;
  }
  return gradient;
}

}  // namespace flotilla

#endif  // FLOTILLA_FORMATION_H_
