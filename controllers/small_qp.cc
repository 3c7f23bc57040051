#include "flotilla/small_qp.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace flotilla {

namespace {
using Matrix3 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

QpResult ClosestFeasiblePoint(int dimension, const Eigen::Vector3d& x0, const QpConstraint* constraints, int count,
                              double tolerance) {
  const int d = dimension;
  QpResult result;
  auto normal = [&](int k) { return constraints[k].c.head(d); };
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> xs = x0.head(d);  // fixed capacity: no allocation
  int active[3] = {-1, -1, -1};
  double u[4] = {0, 0, 0, 0};  // multipliers of the active set, then of the constraint being added
  int q = 0;
  auto slack = [&](int k) { return normal(k).dot(xs) - constraints[k].b; };
  auto met = [&](int k) {
    return slack(k) >= -tolerance * (normal(k).norm() * xs.norm() + std::fabs(constraints[k].b) + 1);
  };
  const int limit = 64 + 8 * count;
  while (true) {
    // the most violated constraint not in the active set
    int p = -1;
    double worst = 0;
    for (int k = 0; k < count; ++k) {
      bool in = false;
      for (int j = 0; j < q; ++j) in = in || active[j] == k;
      if (in || met(k)) continue;
      const double s = slack(k) / std::max(normal(k).norm(), 1e-300);
      if (p < 0 || s < worst) p = k, worst = s;
    }
    if (p < 0) break;
    u[q] = 0;
    while (true) {
      if (++result.iterations > limit) {
        result.status = QpResult::Status::kIterationLimit;
        result.x.head(d) = xs;
        return result;
      }
      const auto n = normal(p);
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> z = n;
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> r(q);
      if (d == 2 && q == 1) {
        // the filter's case, in closed form: n off one normal
        const auto a = normal(active[0]);
        r[0] = a.dot(n) / a.squaredNorm();
        z = n - r[0] * a;
      } else if (d == 2 && q == 2) {
        // two independent normals span the plane: n = N r, by Cramer's rule
        const auto a = normal(active[0]), b = normal(active[1]);
        const double det = a.x() * b.y() - a.y() * b.x();
        r[0] = (n.x() * b.y() - n.y() * b.x()) / det;
        r[1] = (a.x() * n.y() - a.y() * n.x()) / det;
        z.setZero();
      } else if (d == 3 && q == 1) {
        const Eigen::Vector3d a = normal(active[0]);
        r[0] = a.dot(n) / a.squaredNorm();
        z = n - r[0] * a;
      } else if (d == 3 && q == 2) {
        // off two normals: along their cross product; r from the 2x2 normal equations
        const Eigen::Vector3d a = normal(active[0]), b = normal(active[1]), nn = n;
        const Eigen::Vector3d axis = a.cross(b);
        z = axis * (axis.dot(nn) / axis.squaredNorm());
        const Eigen::Vector3d w = nn - Eigen::Vector3d(z);
        const double aa = a.dot(a), ab = a.dot(b), bb = b.dot(b), det = aa * bb - ab * ab;
        r[0] = (bb * a.dot(w) - ab * b.dot(w)) / det;
        r[1] = (aa * b.dot(w) - ab * a.dot(w)) / det;
      } else if (d == 3 && q == 3) {
        // three independent normals span the space: r by Cramer's rule with triple products
        const Eigen::Vector3d a = normal(active[0]), b = normal(active[1]), e = normal(active[2]), nn = n;
        const double det = a.dot(b.cross(e));
        r[0] = nn.dot(b.cross(e)) / det;
        r[1] = a.dot(nn.cross(e)) / det;
        r[2] = a.dot(b.cross(nn)) / det;
        z.setZero();
      } else if (q > 0) {
        // z: n projected off the active normals, r: n in their terms, by Householder QR (normal
        // equations would square the condition of nearly dependent normals)
        Matrix3 N(d, q);
        for (int j = 0; j < q; ++j) N.col(j) = normal(active[j]);
        const Eigen::HouseholderQR<Matrix3> qr(N);
        Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> w = qr.householderQ().transpose() * n;
        r = qr.matrixQR().topLeftCorner(q, q).triangularView<Eigen::Upper>().solve(w.head(q));
        w.head(q).setZero();
        z = qr.householderQ() * w;
        if (q == d) z.setZero();  // the active normals span the space: no primal step
      }
      // the partial step, limited by a multiplier reaching zero, and the full step
      double t1 = kInfinity;
      int drop = -1;
      for (int j = 0; j < q; ++j) {
        if (r[j] > 0 && u[j] / r[j] < t1) t1 = u[j] / r[j], drop = j;
      }
      double t2 = kInfinity;
      const double zn = z.dot(n);
      if (z.norm() > 1e-12 * n.norm() && zn > 0) t2 = -slack(p) / zn;
      const double t = std::min(t1, t2);
      if (t == kInfinity) {
        result.status = QpResult::Status::kInfeasible;
        result.x.head(d) = xs;
        return result;
      }
      if (t2 < kInfinity) xs += t * z;
      for (int j = 0; j < q; ++j) u[j] -= t * r[j];
      u[q] += t;
      if (t2 <= t1) {
        active[q] = p;
        ++q;
        break;
      }
      // drop the constraint whose multiplier reached zero and try p again
      for (int j = drop; j + 1 <= q; ++j) {
        if (j + 1 < q) active[j] = active[j + 1];
        u[j] = u[j + 1];
      }
      --q;
    }
  }
  result.x.head(d) = xs;
  return result;
}

}  // namespace flotilla
