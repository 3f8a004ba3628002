// Signed Euclidean distance between two ellipsoids, in metres: the clearance that the smooth
// separation measure sigma of constraints.hpp (paper, Section 3, collision constraints 1)-3))
// only orders. Used to report clearances of a run; the OCPs keep using sigma.
//
// An ellipsoid E = {x : (x - c)^T Sigma^-1 (x - c) <= 1} has the support function
// h_E(n) = n^T c + sqrt(n^T Sigma n). For two convex sets A, B and d = c_B - c_A, let
//   g(n) = n^T d - sqrt(n^T Sa n) - sqrt(n^T Sb n) = -h_{A-B}(n),   |n| = 1.
// By the separating-hyperplane theorem, max_{|n|=1} g(n) is
//   - the minimum distance between A and B when they are disjoint, and
//   - minus the penetration depth (the length of the shortest translation of B that makes the
//     interiors disjoint) when they overlap: the distance from the origin to the boundary of the
//     Minkowski difference A - B is min_n h_{A-B}(n).
// So one function gives the signed distance on both sides of contact, continuous through it.
// Every g(n) is a lower bound of the signed distance (weak duality), so an unconverged or
// local answer never overstates the clearance.
#pragma once

#include <Eigen/Core>

#include "cotrans/model/constraints.hpp"

namespace cotrans {

/// Result of ellipsoidDistance.
struct EllipsoidDistance {
  /// Signed distance in m: > 0 the minimum distance between the sets, < 0 minus the
  /// penetration depth, 0 on contact.
  double distance = 0.0;
  /// Unit normal n (world) of the optimal supporting planes, pointing from A towards B.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  /// Witness points on the boundaries: point_a = c_A + Sa n / sqrt(n^T Sa n) (support point of A
  /// along n), point_b = c_B - Sb n / sqrt(n^T Sb n). At the optimum
  /// point_b - point_a = distance * normal; when separated they are the closest points.
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero(), point_b = Eigen::Vector3d::Zero();
  int iterations = 0;      ///< Newton iterations, summed over every start
  bool converged = false;  ///< the Riemannian gradient of g met the tolerance
};

/// Signed distance between two ellipsoids (see the file comment), by a safeguarded Newton method
/// on the unit sphere for max_{|n|=1} g(n).
///
/// Disjoint: g is concave and 1-homogeneous, so it has a single local maximum on the sphere where
/// g > 0. The method starts from a direction with g > 0 (d / |d|, (Sa + Sb)^-1 d, or the normal
/// (lambda* Sa + (1 - lambda*) Sb)^-1 d of the separating plane of ellipsoidSeparation) and
/// climbs monotonically, so the result is the exact distance (to about 1e-12 m relative to the
/// sizes involved).
/// Overlapping: g can have several local maxima; the method climbs from 20 starts (+-d, +-that
/// normal and the +- eigenvectors of Sa, Sb and Sa + Sb) and keeps the best. The value is the
/// exact penetration depth whenever one start reaches the global maximum, which it did on every
/// random pair of the tests (checked against a dense search over translation directions); in
/// any case it is a lower bound of the signed distance (a conservative, i.e. at least as deep,
/// penetration).
/// Does not allocate. An overlapping pair costs more than a disjoint one (the multi-start);
/// the cost per pair is BM_EllipsoidDistance's (docs/measurements.md).
EllipsoidDistance ellipsoidDistance(const WorldEllipsoid<double>& A,
                                    const WorldEllipsoid<double>& B);

/// Just the signed distance in m.
inline double ellipsoidSignedDistance(const WorldEllipsoid<double>& A,
                                      const WorldEllipsoid<double>& B) {
  return ellipsoidDistance(A, B).distance;
}

}  // namespace cotrans
