#include "flotilla/formation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/SparseQR>

namespace flotilla {
namespace {

Eigen::Matrix2d Rotation(double angle) {
  Eigen::Matrix2d R;
  R << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return R;
}

std::string Degrees(double radians) {
  std::ostringstream out;
  out << radians * 180.0 / M_PI << " deg";
  return out.str();
}

}  // namespace

double AngleAt(const Vec2& h_k, const Vec2& h_i, const Vec2& h_j) {
  const Vec2 g_ij = (h_j - h_i).normalized();
  const Vec2 g_ik = (h_k - h_i).normalized();
  const double cosine = std::clamp(g_ij.dot(g_ik), -1.0, 1.0);
  const Vec2 rotated(-g_ik.y(), g_ik.x());  // R(π/2) g_ik
  return g_ij.dot(rotated) >= 0 ? std::acos(cosine) : 2 * M_PI - std::acos(cosine);
}

std::string TriangleProblem(const Triangle& t, double tolerance) {
  const double angles[3] = {t.angle_i, t.angle_j, t.angle_k};
  for (double a : angles) {
    if (!std::isfinite(a)) return "an angle is not a finite number";
    if (a <= tolerance || a >= M_PI - tolerance) {
      return "angle " + Degrees(a) + " is outside (0, 180) deg: degenerate, or its vertices are "
             "listed counter-clockwise (the paper's angle convention needs clockwise i, j, k)";
    }
  }
  const double sum = angles[0] + angles[1] + angles[2];
  if (std::fabs(sum - M_PI) > 1e-6) return "angles sum to " + Degrees(sum) + ", not 180 deg";
  return {};
}

Triangle TriangleFromShape(int i, int j, int k, const Eigen::VectorXd& h) {
  return TriangleFromShape(i, j, k, h.segment<2>(2 * i), h.segment<2>(2 * j), h.segment<2>(2 * k));
}

Triangle TriangleFromShape(int i, int j, int k, const Vec2& hi, const Vec2& hj, const Vec2& hk) {
  Triangle t;
  t.i = i;
  t.j = j;
  t.k = k;
  t.angle_i = AngleAt(hk, hi, hj);
  t.angle_j = AngleAt(hi, hj, hk);
  t.angle_k = AngleAt(hj, hk, hi);
  return t;
}

TriangleBlocks BlocksOf(const Triangle& t) {
  const Eigen::Matrix2d Rt = Rotation(t.angle_i).transpose();
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
  TriangleBlocks b;
  b.A_i = std::sin(t.angle_k) * I - std::sin(t.angle_j) * Rt;
  b.A_j = std::sin(t.angle_j) * Rt;
  b.A_k = -std::sin(t.angle_k) * I;
  return b;
}

Formation::Formation(int n, std::vector<int> leaders, std::vector<Triangle> triangles)
    : n_(n), leaders_(std::move(leaders)), triangles_(std::move(triangles)) {
  if (n < 3) throw std::invalid_argument("a formation needs at least 3 agents");
  std::set<int> leader_set(leaders_.begin(), leaders_.end());
  for (int l : leaders_) {
    if (l < 0 || l >= n) throw std::invalid_argument("leader index out of range");
  }
  for (int a = 0; a < n; ++a) {
    if (!leader_set.count(a)) followers_.push_back(a);
  }
  triangles_of_.assign(n, {});
  neighbours_.assign(n, {});
  std::vector<Eigen::Triplet<double>> entries;
  for (size_t t = 0; t < triangles_.size(); ++t) {
    const Triangle& tri = triangles_[t];
    const int v[3] = {tri.i, tri.j, tri.k};
    for (int a : v) {
      if (a < 0 || a >= n) throw std::invalid_argument("triangle '" + tri.name + "': vertex out of range");
    }
    if (tri.i == tri.j || tri.j == tri.k || tri.i == tri.k) {
      throw std::invalid_argument("triangle '" + tri.name + "': a vertex is repeated");
    }
    const std::string problem = TriangleProblem(tri);
    if (!problem.empty()) throw std::invalid_argument("triangle '" + tri.name + "': " + problem);
    blocks_.push_back(BlocksOf(tri));
    const int row = 2 * static_cast<int>(t);
    const Eigen::Matrix2d* A[3] = {&blocks_.back().A_i, &blocks_.back().A_j, &blocks_.back().A_k};
    for (int e = 0; e < 3; ++e) {
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 2; ++c) entries.emplace_back(row + r, 2 * v[e] + c, (*A[e])(r, c));
      }
    }
    for (int a : v) {
      triangles_of_[a].push_back(static_cast<int>(t));
      for (int b : v) {
        auto& nb = neighbours_[a];
        if (b != a && std::find(nb.begin(), nb.end(), b) == nb.end()) nb.push_back(b);
      }
    }
  }
  // the parts: agents joined by triangles (a breadth-first walk over neighbours)
  part_of_.assign(n, -1);
  for (int a = 0; a < n; ++a) {
    if (part_of_[a] >= 0) continue;
    std::vector<int> queue = {a};
    part_of_[a] = parts_;
    for (size_t q = 0; q < queue.size(); ++q) {
      for (int b : neighbours_[queue[q]]) {
        if (part_of_[b] < 0) part_of_[b] = parts_, queue.push_back(b);
      }
    }
    ++parts_;
  }
  R_.resize(2 * static_cast<int>(triangles_.size()), 2 * n);
  R_.setFromTriplets(entries.begin(), entries.end());
  L_ = (R_.transpose() * R_).pruned();

  // partition by role: a selection matrix per group, so the blocks stay sparse
  auto selection = [&](const std::vector<int>& agents) {
    Eigen::SparseMatrix<double> S(2 * static_cast<int>(agents.size()), 2 * n);
    std::vector<Eigen::Triplet<double>> ones;
    for (size_t k = 0; k < agents.size(); ++k) {
      ones.emplace_back(2 * static_cast<int>(k), 2 * agents[k], 1.0);
      ones.emplace_back(2 * static_cast<int>(k) + 1, 2 * agents[k] + 1, 1.0);
    }
    S.setFromTriplets(ones.begin(), ones.end());
    return S;
  };
  const Eigen::SparseMatrix<double> Sf = selection(followers_), Sl = selection(leaders_);
  lff_ = Sf * L_ * Sf.transpose();
  lfl_ = Sf * L_ * Sl.transpose();
  lff_ldlt_.compute(lff_);
}

LocalGradient Formation::LocalGradientOf(int a) const {
  LocalGradient g;
  const std::vector<int>& nb = neighbours_[a];
  g.slots_.assign(nb.size(), Eigen::Matrix2d::Zero());
  auto slot = [&](int b) { return static_cast<int>(std::find(nb.begin(), nb.end(), b) - nb.begin()); };
  for (int t : triangles_of_[a]) {
    const Triangle& tri = triangles_[t];
    const TriangleBlocks& b = blocks_[t];
    const Eigen::Matrix2d& own = tri.i == a ? b.A_i : (tri.j == a ? b.A_j : b.A_k);
    // the two other vertices and their blocks
    int others[2], k = 0;
    const Eigen::Matrix2d* blocks[2];
    if (tri.i != a) { others[k] = tri.i; blocks[k++] = &b.A_i; }
    if (tri.j != a) { others[k] = tri.j; blocks[k++] = &b.A_j; }
    if (tri.k != a) { others[k] = tri.k; blocks[k++] = &b.A_k; }
    g.slots_[slot(others[0])] += own.transpose() * *blocks[0];
    g.slots_[slot(others[1])] += own.transpose() * *blocks[1];
  }
  return g;
}

RigidityReport Formation::Rigidity(double relative_tolerance, bool estimate_smallest) const {
  RigidityReport report;
  // 2k - 4 for each part of k >= 3 agents; an agent in no triangle adds nothing, and is free:
  // the formation is then not rigid whatever the rank
  std::vector<int> agents_in(static_cast<size_t>(parts_), 0);
  for (int a = 0; a < n_; ++a) ++agents_in[static_cast<size_t>(part_of_[a])];
  report.expected_rank = 0;
  bool alone = false;
  for (int k : agents_in) {
    report.expected_rank += std::max(0, 2 * k - 4);
    alone = alone || k < 3;
  }
  const double size = static_cast<double>(std::max(R_.rows(), R_.cols()));
  if (R_.cols() <= 600) {
    report.method = "singular values";
    Eigen::BDCSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(R_)};
    report.singular_values = svd.singularValues();
    const double largest = report.singular_values.size() ? report.singular_values.maxCoeff() : 0.0;
    report.tolerance = relative_tolerance * size * largest;
    report.rank = static_cast<int>((report.singular_values.array() > report.tolerance).count());
  } else if (R_.cols() <= kRankTestColumns) {
    report.method = "sparse QR";
    Eigen::SparseMatrix<double> R = R_;
    R.makeCompressed();
    Eigen::SparseQR<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> qr;
    // the blocks have entries of order 1, so the threshold is relative to that scale
    report.tolerance = relative_tolerance * size;
    qr.setPivotThreshold(report.tolerance);
    qr.compute(R);
    report.rank = static_cast<int>(qr.rank());
  } else {
    // Above this size the QR costs minutes; what tracking needs is L_ff > 0, a unique h^F* for
    // any leaders. ker R_A holds the four similarity motions; L_ff > 0 says no nonzero motion
    // fixes the leaders. With two leaders that is rank 2n - 4 exactly (a similarity fixing two
    // distinct points is the identity); with more it is the weaker property that suffices.
    report.method = "L_ff positive definite (sparse LDLT)";
    report.rank_computed = false;
    report.rank = -1;
  }
  report.rigid = report.rank == report.expected_rank && !alone;

  // L_ff: positive definite when its sparse LDLT has a positive diagonal
  if (lff_.rows() > 0 && lff_ldlt_.info() == Eigen::Success) {
    report.lff_positive_definite = lff_ldlt_.vectorD().minCoeff() > relative_tolerance * size;
    // the largest fleets' estimate is most of their load: on request (EstimateSmallestLffEigenvalue)
    if (report.lff_positive_definite && lff_.rows() > 1000) {
      if (estimate_smallest) {
        EstimateSmallestLffEigenvalue(&report);
      } else {
        report.lff_smallest_eigenvalue = std::numeric_limits<double>::quiet_NaN();
        report.lff_smallest_converged = false;
      }
    }
  }
  if (!report.rank_computed && leaders_.size() == 2 && report.lff_positive_definite) {
    report.rank = report.expected_rank;
    report.rigid = true;
  }
  if (lff_.rows() > 0 && lff_.rows() <= 1000) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig{Eigen::MatrixXd(lff_)};
    report.lff_eigenvalues = eig.eigenvalues();
    report.lff_smallest_eigenvalue = report.lff_eigenvalues.minCoeff();
    report.lff_positive_definite = report.lff_positive_definite && report.lff_smallest_eigenvalue > 0;
  }
  return report;
}

void Formation::EstimateSmallestLffEigenvalue(RigidityReport* report) const {
  // smallest eigenvalue by inverse iteration on the factorisation, estimated by the Rayleigh
  // quotient (its error falls with the square of the eigenvalue ratio), in place: fresh
  // vectors of a 100,000-vessel fleet cost more in page clearing than the solves
  Eigen::VectorXd x(lff_.rows()), y(lff_.rows());
  for (Eigen::Index k = 0; k < x.size(); ++k) x(k) = std::sin(1.0 + static_cast<double>(k));  // generic start
  x.normalize();
  double lambda = 0;
  report->lff_smallest_converged = false;
  for (int k = 0; k < 100 && !report->lff_smallest_converged; ++k) {
    y = lff_ldlt_.solve(x);  // into y's storage
    const double next = 1.0 / x.dot(y);  // x unit: x^T L_ff^-1 x -> 1 / lambda_min, from above
    x = y / y.norm();
    report->lff_smallest_converged = std::fabs(next - lambda) < 1e-10 * next;  // printed to 6 digits
    lambda = next;
  }
  report->lff_smallest_eigenvalue = lambda;
}

Eigen::VectorXd Formation::DesiredFollowers(const Eigen::VectorXd& leader_points) const {
  return lff_ldlt_.solve(-lfl_ * leader_points);
}

Eigen::VectorXd Formation::DesiredConfiguration(const Eigen::VectorXd& h) const {
  Eigen::VectorXd leader_points(2 * leaders_.size());
  for (size_t a = 0; a < leaders_.size(); ++a) leader_points.segment<2>(2 * a) = h.segment<2>(2 * leaders_[a]);
  const Eigen::VectorXd follower_points = DesiredFollowers(leader_points);
  Eigen::VectorXd desired = h;
  for (size_t a = 0; a < followers_.size(); ++a) desired.segment<2>(2 * followers_[a]) = follower_points.segment<2>(2 * a);
  return desired;
}

double Formation::ShapeError(const Eigen::VectorXd& h) const {
  double worst = 0;
  for (const Triangle& t : triangles_) {
    const Vec2 hi = h.segment<2>(2 * t.i), hj = h.segment<2>(2 * t.j), hk = h.segment<2>(2 * t.k);
    worst = std::max({worst, std::fabs(AngleAt(hk, hi, hj) - t.angle_i), std::fabs(AngleAt(hi, hj, hk) - t.angle_j),
                      std::fabs(AngleAt(hj, hk, hi) - t.angle_k)});
  }
  return worst;
}

}  // namespace flotilla
