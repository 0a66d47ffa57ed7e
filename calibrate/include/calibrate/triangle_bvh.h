#pragma once
// Axis-aligned bounding-box tree over the triangles of a mesh, for the two geometric queries the
// calibration needs: the exact closest point on the surface (landmark checks, Hausdorff
// measurement) and all intersections of a ray or segment with the surface (cage distance
// reduction, inside/outside classification of the harmonic grid).
//
// The tree keeps references to V (#V×3) and F (#F×3); they must outlive it. Degenerate
// triangles are kept for closest-point queries (the point–triangle distance handles them) and
// never reported as ray hits.
#include <Eigen/Core>
#include <vector>

#include "common/mesh.h"

namespace calibrate {

struct SurfacePoint {
  double distance = 0;  // to the query point
  int face = -1;        // index into F
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // w.r.t. F.row(face)
};

struct RayHit {
  double t = 0;  // ray parameter: origin + t·direction
  int face = -1;
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
  double facing = 0;  // sign of dot(direction, face normal): > 0 leaves through the face
};

class TriangleBvh {
 public:
  TriangleBvh(const th::MatX3d& V, const th::MatX3i& F);

  // Closest surface point to q. Exact (Ericson's point–triangle test), no distance cap.
  // hintFace (optional): a face likely to be near q (e.g. the previous closest face of a
  // point that moved a little); it only speeds the search up; the distance found is the same.
  SurfacePoint closest(const Eigen::Vector3d& q, int hintFace = -1) const;

  // Every intersection with t in [tMin, tMax], sorted by t. `direction` need not be unit length.
  // edgeTolerance > 0 widens each triangle by that much in barycentric terms, so a ray through
  // a vertex or along an edge is never lost to rounding (it may then be reported twice: use it
  // for nearest/farthest hits, not for crossing counts).
  std::vector<RayHit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                double tMin, double tMax, double edgeTolerance = 0) const;

  // After the referenced vertices moved (same F): the boxes recomputed, the tree kept. Queries
  // stay exact; they only slow down when the moves reorder the triangles a lot. Why: one pose
  // after another of an animated mesh costs a pass over the triangles, not a rebuild.
  void refit();

  const th::MatX3d& vertices() const { return m_V; }
  const th::MatX3i& faces() const { return m_F; }

 private:
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
    int first = 0, count = 0;  // leaf: triangles m_order[first, first+count)
    int left = -1, right = -1;
  };
  int build(int first, int count);
  const th::MatX3d& m_V;
  const th::MatX3i& m_F;
  std::vector<int> m_order;
  std::vector<Eigen::Vector3d> m_centroid;
  std::vector<Node> m_nodes;
};

// Barycentric coordinates of p w.r.t. triangle abc (p assumed in its plane; degenerate → a).
Eigen::Vector3d barycentricOf(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace calibrate
