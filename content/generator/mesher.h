#pragma once
// Surface extraction and adaptive remeshing of an implicit surface.
//   surfaceNets: naive surface nets on a uniform grid (one vertex per sign-changing cell, one
//     quad per sign-changing grid edge, split along the shorter diagonal). Closed for a field
//     that is positive on the grid's boundary. Faces counter-clockwise seen from outside.
//   adaptiveDecimate: midpoint edge collapses, shortest relative to the target length first,
//     each new vertex projected back onto the zero set; collapses that break the link condition
//     or flip / sliver a face are refused. Gives density that follows `targetLength`.
//   relaxTangential: tangential Laplacian smoothing with re-projection (triangle quality).
// All deterministic: grid scan order, ties broken by vertex index.
#include <functional>

#include "common/mesh.h"
#include "sdf.h"

namespace content {

using Field = std::function<double(const Vec3&)>;

th::Mesh surfaceNets(const Field& f, const Vec3& lo, const Vec3& hi, double h);
// Newton steps onto the zero set. A projection that would move p farther than maxMove (the
// field is only a distance bound near thin features, so its gradient can point at the other
// sheet) is refused: p is left where it was and false returned.
bool projectToSurface(const Field& f, Vec3& p, int iterations = 4, double maxMove = 1e9);
void adaptiveDecimate(th::Mesh& mesh, const Field& f, const Field& targetLength,
                      double collapseBelow = 0.75);
void relaxTangential(th::Mesh& mesh, const Field& f, int iterations);

}  // namespace content
