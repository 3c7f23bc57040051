// The small QPs of a safety filter, solved exactly: the point of a polyhedron in R^d (d <= 3)
// closest to x0, min |x - x0|^2 subject to c_k . x >= b_k, by Goldfarb and Idnani's dual
// active-set method (Math. Programming 27, 1983). It ends in finitely many steps, at the exact
// minimiser up to rounding, or says the constraints have no common point. Allocates nothing.
#ifndef FLOTILLA_SMALL_QP_H_
#define FLOTILLA_SMALL_QP_H_

#include <Eigen/Core>

namespace flotilla {

// Not initialized by default (as Eigen's vectors are not): a filter's array of them is built at
// every evaluation, and zeroing it was a tenth of the filter's cost.
struct QpConstraint {
  Eigen::Vector3d c;  // components past the dimension are ignored
  double b;
};

struct QpResult {
  enum class Status { kSolved, kInfeasible, kIterationLimit };
  Status status = Status::kSolved;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  int iterations = 0;  // constraints added and dropped
};

// `dimension` is 1, 2 or 3; a constraint counts as met when c . x >= b - tolerance (|c| |x| + |b| + 1)
QpResult ClosestFeasiblePoint(int dimension, const Eigen::Vector3d& x0, const QpConstraint* constraints, int count,
                              double tolerance = 1e-12);

}  // namespace flotilla

#endif  // FLOTILLA_SMALL_QP_H_
