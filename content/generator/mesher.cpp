#include "mesher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <queue>
#include <vector>

namespace content {
namespace {

// Forward differences from the known value fp (three evaluations instead of six).
Vec3 gradient(const Field& f, const Vec3& p, double fp) {
  const double e = 1e-4;
  return Vec3(f(p + Vec3(e, 0, 0)) - fp, f(p + Vec3(0, e, 0)) - fp, f(p + Vec3(0, 0, e)) - fp) / e;
}

double triangleQuality(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double area2 = (b - a).cross(c - a).norm();
  const double s = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  return s > 0 ? 2.0 * std::sqrt(3.0) * area2 / s : 0.0;  // 1 for equilateral
}

}  // namespace

bool projectToSurface(const Field& f, Vec3& p, int iterations, double maxMove) {
  const Vec3 start = p;
  for (int it = 0; it < iterations; ++it) {
    const double d = f(p);
    if (std::abs(d) < 1e-5) break;
    const Vec3 g = gradient(f, p, d);
    const double g2 = g.squaredNorm();
    if (g2 < 1e-12) break;
    Vec3 step = d * g / g2;
    const double len = step.norm();
    if (len > 0.2) step *= 0.2 / len;  // stay local near thin features
    p -= step;
  }
  if ((p - start).norm() > maxMove) {
    p = start;
    return false;
  }
  return true;
}

th::Mesh surfaceNets(const Field& f, const Vec3& lo, const Vec3& hi, double h) {
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h)) + 1;
  const int nz = static_cast<int>(std::ceil((hi.z() - lo.z()) / h)) + 1;
  auto node = [&](int i, int j, int k) { return (static_cast<size_t>(k) * ny + j) * nx + i; };
  auto pos = [&](int i, int j, int k) {
    return Vec3(lo.x() + i * h, lo.y() + j * h, lo.z() + k * h);
  };
  std::vector<float> value(static_cast<size_t>(nx) * ny * nz);
  // Coarse pass on blocks of B³ cells: blocks far from the surface are filled without
  // evaluating every node (the field is a distance bound, so the sign cannot change there).
  // A node shared with a near block keeps its exact value (so crossings stay exact).
  const int B = 4;
  const double reach = 1.5 * B * h * std::sqrt(3.0) + 0.3;
  std::vector<char> exact(value.size(), 0);
  for (int bk = 0; bk < nz; bk += B)
    for (int bj = 0; bj < ny; bj += B)
      for (int bi = 0; bi < nx; bi += B) {
        const int ei = std::min(bi + B, nx - 1), ej = std::min(bj + B, ny - 1),
                  ek = std::min(bk + B, nz - 1);
        const Vec3 centre = 0.5 * (pos(bi, bj, bk) + pos(ei, ej, ek));
        const double dc = f(centre);
        const bool far = std::abs(dc) > reach;
        for (int k = bk; k <= ek; ++k)
          for (int j = bj; j <= ej; ++j)
            for (int i = bi; i <= ei; ++i) {
              const size_t id = node(i, j, k);
              if (far) {
                if (!exact[id]) value[id] = static_cast<float>(dc);
              } else if (!exact[id]) {
                value[id] = static_cast<float>(f(pos(i, j, k)));
                exact[id] = 1;
              }
            }
      }
  // One vertex per cell with a sign change: the mean of the edge crossings.
  std::vector<int> cellVertex(static_cast<size_t>(nx) * ny * nz, -1);
  std::vector<Vec3> verts;
  static const int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  static const int kEdge[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                   {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        float v[8];
        int inside = 0;
        for (int c = 0; c < 8; ++c) {
          v[c] = value[node(i + kCorner[c][0], j + kCorner[c][1], k + kCorner[c][2])];
          inside += v[c] < 0;
        }
        if (inside == 0 || inside == 8) continue;
        Vec3 sum = Vec3::Zero();
        int count = 0;
        for (const auto& e : kEdge) {
          const float a = v[e[0]], b = v[e[1]];
          if ((a < 0) == (b < 0)) continue;
          const double t = a / (a - b);
          const Vec3 pa = pos(i + kCorner[e[0]][0], j + kCorner[e[0]][1], k + kCorner[e[0]][2]);
          const Vec3 pb = pos(i + kCorner[e[1]][0], j + kCorner[e[1]][1], k + kCorner[e[1]][2]);
          sum += pa + t * (pb - pa);
          ++count;
        }
        cellVertex[node(i, j, k)] = static_cast<int>(verts.size());
        verts.push_back(sum / count);
      }
  // One quad per sign-changing grid edge, around the edge counter-clockwise seen from outside.
  std::vector<std::array<int, 3>> faces;
  auto cell = [&](int i, int j, int k) { return cellVertex[node(i, j, k)]; };
  auto emit = [&](int a, int b, int c, int d, bool flip) {
    if (flip) std::swap(b, d);
    // Shorter diagonal.
    if ((verts[a] - verts[c]).squaredNorm() <= (verts[b] - verts[d]).squaredNorm()) {
      faces.push_back({a, b, c});
      faces.push_back({a, c, d});
    } else {
      faces.push_back({a, b, d});
      faces.push_back({b, c, d});
    }
  };
  for (int k = 1; k + 1 < nz; ++k)
    for (int j = 1; j + 1 < ny; ++j)
      for (int i = 1; i + 1 < nx; ++i) {
        const float v0 = value[node(i, j, k)];
        // x edge (i,j,k)-(i+1,j,k): cells around it in the (y, z) plane.
        if (i + 1 < nx - 1 || true) {
          const float v1 = value[node(i + 1, j, k)];
          if ((v0 < 0) != (v1 < 0))
            emit(cell(i, j - 1, k - 1), cell(i, j, k - 1), cell(i, j, k), cell(i, j - 1, k),
                 !(v0 < 0));
        }
        {
          const float v1 = value[node(i, j + 1, k)];  // y edge: cells in the (z, x) plane
          if ((v0 < 0) != (v1 < 0))
            emit(cell(i - 1, j, k - 1), cell(i - 1, j, k), cell(i, j, k), cell(i, j, k - 1),
                 !(v0 < 0));
        }
        {
          const float v1 = value[node(i, j, k + 1)];  // z edge: cells in the (x, y) plane
          if ((v0 < 0) != (v1 < 0))
            emit(cell(i - 1, j - 1, k), cell(i, j - 1, k), cell(i, j, k), cell(i - 1, j, k),
                 !(v0 < 0));
        }
      }
  th::Mesh m;
  m.V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (size_t i = 0; i < verts.size(); ++i)
    m.V.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i)
    for (int c = 0; c < 3; ++c)
      m.F(static_cast<Eigen::Index>(i), c) = faces[i][static_cast<size_t>(c)];
  return m;
}

namespace {

struct WorkMesh {
  std::vector<Vec3> V;
  std::vector<std::array<int, 3>> F;
  std::vector<char> faceAlive, vertAlive;
  std::vector<std::vector<int>> vf;
  std::vector<int> version;

  explicit WorkMesh(const th::Mesh& m) {
    V.resize(static_cast<size_t>(m.V.rows()));
    for (size_t i = 0; i < V.size(); ++i) V[i] = m.V.row(static_cast<Eigen::Index>(i)).transpose();
    F.resize(static_cast<size_t>(m.F.rows()));
    vf.resize(V.size());
    for (size_t f = 0; f < F.size(); ++f)
      for (int c = 0; c < 3; ++c) {
        F[f][static_cast<size_t>(c)] = m.F(static_cast<Eigen::Index>(f), c);
        vf[static_cast<size_t>(F[f][static_cast<size_t>(c)])].push_back(static_cast<int>(f));
      }
    faceAlive.assign(F.size(), 1);
    vertAlive.assign(V.size(), 1);
    version.assign(V.size(), 0);
  }
  std::vector<int> neighbours(int v) const {
    std::vector<int> n;
    for (int f : vf[static_cast<size_t>(v)])
      for (int c : F[static_cast<size_t>(f)])
        if (c != v) n.push_back(c);
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  }
  th::Mesh compact() const {
    std::vector<int> remap(V.size(), -1);
    int n = 0;
    for (size_t i = 0; i < V.size(); ++i)
      if (vertAlive[i] && !vf[i].empty()) remap[i] = n++;
    th::Mesh m;
    m.V.resize(n, 3);
    for (size_t i = 0; i < V.size(); ++i)
      if (remap[i] >= 0) m.V.row(remap[i]) = V[i].transpose();
    int nf = 0;
    for (size_t f = 0; f < F.size(); ++f) nf += faceAlive[f];
    m.F.resize(nf, 3);
    int k = 0;
    for (size_t f = 0; f < F.size(); ++f)
      if (faceAlive[f]) {
        for (int c = 0; c < 3; ++c)
          m.F(k, c) = remap[static_cast<size_t>(F[f][static_cast<size_t>(c)])];
        ++k;
      }
    return m;
  }
};

Vec3 faceNormal(const Vec3& a, const Vec3& b, const Vec3& c) {
  return (b - a).cross(c - a);
}

}  // namespace

void adaptiveDecimate(th::Mesh& mesh, const Field& f, const Field& targetLength,
                      double collapseBelow) {
  WorkMesh w(mesh);
  struct Item {
    double cost;
    int u, v, vu, vv;
    bool operator>(const Item& o) const {
      if (cost != o.cost) return cost > o.cost;
      if (u != o.u) return u > o.u;
      return v > o.v;
    }
  };
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  std::vector<double> target(w.V.size());
  for (size_t i = 0; i < w.V.size(); ++i) target[i] = targetLength(w.V[i]);
  auto push = [&](int u, int v) {
    if (u > v) std::swap(u, v);
    const double cost = (w.V[static_cast<size_t>(u)] - w.V[static_cast<size_t>(v)]).norm() /
                        std::min(target[static_cast<size_t>(u)], target[static_cast<size_t>(v)]);
    if (cost < collapseBelow)
      heap.push({cost, u, v, w.version[static_cast<size_t>(u)], w.version[static_cast<size_t>(v)]});
  };
  for (size_t fi = 0; fi < w.F.size(); ++fi)
    for (int c = 0; c < 3; ++c) {
      const int a = w.F[fi][static_cast<size_t>(c)], b = w.F[fi][static_cast<size_t>((c + 1) % 3)];
      if (a < b) push(a, b);
    }
  while (!heap.empty()) {
    const Item it = heap.top();
    heap.pop();
    const size_t u = static_cast<size_t>(it.u), v = static_cast<size_t>(it.v);
    if (!w.vertAlive[u] || !w.vertAlive[v] || w.version[u] != it.vu || w.version[v] != it.vv)
      continue;
    // Faces on the edge, and the link condition.
    std::vector<int> shared;
    for (int fu : w.vf[u])
      for (int c : w.F[static_cast<size_t>(fu)])
        if (c == it.v) shared.push_back(fu);
    if (shared.size() != 2) continue;
    const std::vector<int> nu = w.neighbours(it.u), nv = w.neighbours(it.v);
    std::vector<int> common;
    std::set_intersection(nu.begin(), nu.end(), nv.begin(), nv.end(), std::back_inserter(common));
    if (common.size() != 2) continue;
    if (nu.size() <= 3 || nv.size() <= 3) continue;
    Vec3 p = 0.5 * (w.V[u] + w.V[v]);
    if (!projectToSurface(f, p, 2, 0.3 * (w.V[u] - w.V[v]).norm() + 0.01)) continue;
    bool ok = true;
    for (size_t side : {u, v}) {
      for (int fi : w.vf[side]) {
        if (std::find(shared.begin(), shared.end(), fi) != shared.end()) continue;
        std::array<Vec3, 3> before, after;
        for (int c = 0; c < 3; ++c) {
          const size_t vi =
              static_cast<size_t>(w.F[static_cast<size_t>(fi)][static_cast<size_t>(c)]);
          before[static_cast<size_t>(c)] = w.V[vi];
          after[static_cast<size_t>(c)] = (vi == u || vi == v) ? p : w.V[vi];
        }
        const Vec3 n0 = faceNormal(before[0], before[1], before[2]);
        const Vec3 n1 = faceNormal(after[0], after[1], after[2]);
        if (n1.norm() < 1e-12 || n0.normalized().dot(n1.normalized()) < 0.5 ||
            triangleQuality(after[0], after[1], after[2]) < 0.2) {
          ok = false;
          break;
        }
      }
      if (!ok) break;
    }
    if (!ok) continue;
    // Collapse v into u.
    for (int fi : shared) w.faceAlive[static_cast<size_t>(fi)] = 0;
    for (int fi : w.vf[v]) {
      if (!w.faceAlive[static_cast<size_t>(fi)]) continue;
      for (int& c : w.F[static_cast<size_t>(fi)])
        if (c == it.v) c = it.u;
      w.vf[u].push_back(fi);
    }
    w.vf[v].clear();
    w.vertAlive[v] = 0;
    auto& list = w.vf[u];
    list.erase(std::remove_if(list.begin(), list.end(),
                              [&](int fi) { return !w.faceAlive[static_cast<size_t>(fi)]; }),
               list.end());
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    for (int c : common) {
      auto& l = w.vf[static_cast<size_t>(c)];
      l.erase(std::remove_if(l.begin(), l.end(),
                             [&](int fi) { return !w.faceAlive[static_cast<size_t>(fi)]; }),
              l.end());
    }
    w.V[u] = p;
    target[u] = targetLength(p);
    w.version[u]++;
    for (int n : w.neighbours(it.u)) {
      w.version[static_cast<size_t>(n)] += 0;  // neighbours keep their other edges
      push(it.u, n);
    }
  }
  mesh = w.compact();
}

void relaxTangential(th::Mesh& mesh, const Field& f, int iterations) {
  const int n = mesh.vertexCount();
  std::vector<std::vector<int>> nbr(static_cast<size_t>(n));
  for (Eigen::Index fi = 0; fi < mesh.F.rows(); ++fi)
    for (int c = 0; c < 3; ++c) {
      nbr[static_cast<size_t>(mesh.F(fi, c))].push_back(mesh.F(fi, (c + 1) % 3));
      nbr[static_cast<size_t>(mesh.F(fi, (c + 1) % 3))].push_back(mesh.F(fi, c));
    }
  for (auto& l : nbr) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  for (int it = 0; it < iterations; ++it) {
    const th::MatX3d N = th::vertexNormals(mesh.V, mesh.F);
    th::MatX3d next = mesh.V;
    for (int i = 0; i < n; ++i) {
      if (nbr[static_cast<size_t>(i)].empty()) continue;
      Vec3 c = Vec3::Zero();
      for (int j : nbr[static_cast<size_t>(i)]) c += mesh.V.row(j).transpose();
      c /= static_cast<double>(nbr[static_cast<size_t>(i)].size());
      const Vec3 p = mesh.V.row(i).transpose();
      const Vec3 nn = N.row(i).transpose();
      Vec3 d = c - p;
      d -= nn * nn.dot(d);
      Vec3 q = p + 0.5 * d;
      if (!projectToSurface(f, q, 3, 0.05 + 0.1 * d.norm())) q = p;
      next.row(i) = q.transpose();
    }
    mesh.V = next;
  }
}

}  // namespace content
