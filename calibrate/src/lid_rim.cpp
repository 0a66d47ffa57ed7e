#include "calibrate/lid_rim.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace calibrate {
namespace {

enum Seen : char { kVisible = 0, kBehindSkin = 1, kBehindPart = 2 };

}  // namespace

LidRim findLidRim(const LidRimInput& in) {
  LidRim out;
  const th::MatX3d& V = *in.V;
  const th::MatX3i& F = *in.F;
  const std::vector<int>& label = *in.label;
  const std::vector<std::vector<int>>& nb = *in.skinNeighbours;
  const int nv = static_cast<int>(V.rows());
  const double span = in.xHi - in.xLo, H = in.height;
  if (!(span > 0) || !(H > 0)) {
    out.why = "no carried ring";
    return out;
  }
  const Eigen::Vector3d& c = in.centre;
  const auto inWindow = [&](int v) {
    return V(v, 0) > in.xLo - 0.4 * span && V(v, 0) < in.xHi + 0.4 * span &&
           std::abs(V(v, 1) - c.y()) < 0.6 * span && std::abs(V(v, 2) - c.z()) < span;
  };
  // What a ray toward the viewer (+Z) from each skin vertex of the window meets first.
  // Hidden = hidden along +Z and along +Z tilted 8° up, down, left and right: the frame is
  // found to a few degrees (up to ~6° on the shared heads), and a fold that hides a vertex only
  // in one exact direction is not the lids'.
  const double tilt = 8 * 3.141592653589793 / 180;
  const Eigen::Vector3d views[] = {Eigen::Vector3d(0, 0, 1),
                                   Eigen::Vector3d(0, std::sin(tilt), std::cos(tilt)),
                                   Eigen::Vector3d(0, -std::sin(tilt), std::cos(tilt)),
                                   Eigen::Vector3d(std::sin(tilt), 0, std::cos(tilt)),
                                   Eigen::Vector3d(-std::sin(tilt), 0, std::cos(tilt))};
  const auto seenFrom = [&](int v) {
    Seen s = kVisible;
    for (const Eigen::Vector3d& toViewer : views) {
      Seen t = kVisible;
      for (const RayHit& h : in.bvh->intersect(V.row(v).transpose(), toViewer, 1e-4 * H, 2 * H)) {
        if (F(h.face, 0) == v || F(h.face, 1) == v || F(h.face, 2) == v) continue;
        t = label[static_cast<size_t>(F(h.face, 0))] == 0 ? kBehindSkin : kBehindPart;
        break;
      }
      if (t == kVisible) return kVisible;
      if (s == kVisible || t == kBehindPart) s = t;
    }
    return s;
  };
  std::vector<int> window;
  std::vector<char> win(static_cast<size_t>(nv), 0), seen(static_cast<size_t>(nv), kVisible);
  bool partSeen = false;  // an eyeball (a separate part) seen from the front within the ring
  for (int v = 0; v < nv; ++v) {
    if (!inWindow(v)) continue;
    if (label[static_cast<size_t>(v)] != 0) {
      if (!partSeen && V(v, 0) > in.xLo && V(v, 0) < in.xHi && seenFrom(v) == kVisible)
        partSeen = true;
      continue;
    }
    window.push_back(v);
    win[static_cast<size_t>(v)] = 1;
    seen[static_cast<size_t>(v)] = seenFrom(v);
  }
  // The window's edge length (median), the unit of "a vertex row".
  std::vector<double> edges;
  for (const int v : window)
    for (const int w : nb[static_cast<size_t>(v)])
      if (w > v && win[static_cast<size_t>(w)]) edges.push_back((V.row(v) - V.row(w)).norm());
  if (edges.empty()) {
    out.why = "no skin near the carried ring";
    return out;
  }
  std::nth_element(edges.begin(), edges.begin() + static_cast<long>(edges.size() / 2), edges.end());
  const double h = edges[edges.size() / 2], tau = 0.25 * h;

  // The rim: visible skin next to hidden skin, in connected runs (along the rim, or across one
  // hidden vertex behind it); the run near the ring that spans most in x.
  const auto rimOf = [&](bool behindPartOnly, std::vector<char>& rim) {
    const auto hides = [&](int w) {
      return win[static_cast<size_t>(w)] &&
             (behindPartOnly ? seen[static_cast<size_t>(w)] == kBehindPart
                             : seen[static_cast<size_t>(w)] != kVisible);
    };
    rim.assign(static_cast<size_t>(nv), 0);
    for (const int v : window)
      if (seen[static_cast<size_t>(v)] == kVisible)
        for (const int w : nb[static_cast<size_t>(v)])
          if (hides(w)) {
            rim[static_cast<size_t>(v)] = 1;
            break;
          }
    std::vector<int> best, run, stack;
    double bestSpan = 0;
    std::vector<char> done(static_cast<size_t>(nv), 0);
    for (const int s : window) {
      if (!rim[static_cast<size_t>(s)] || done[static_cast<size_t>(s)]) continue;
      run.clear();
      stack = {s};
      done[static_cast<size_t>(s)] = 1;
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        run.push_back(v);
        m += V.row(v).transpose();
        lo = std::min(lo, V(v, 0));
        hi = std::max(hi, V(v, 0));
        for (const int u : nb[static_cast<size_t>(v)]) {
          if (rim[static_cast<size_t>(u)] && !done[static_cast<size_t>(u)])
            done[static_cast<size_t>(u)] = 1, stack.push_back(u);
          if (!hides(u)) continue;
          for (const int w : nb[static_cast<size_t>(u)])
            if (rim[static_cast<size_t>(w)] && !done[static_cast<size_t>(w)])
              done[static_cast<size_t>(w)] = 1, stack.push_back(w);
        }
      }
      m /= static_cast<double>(run.size());
      if ((m - c).norm() < 0.1 * H && hi - lo > bestSpan) bestSpan = hi - lo, best = run;
    }
    return std::pair(best, bestSpan);
  };
  std::vector<char> rim;
  const std::vector<int> best = rimOf(false, rim).first;
  if (partSeen) {
    // An eyeball is seen: the lids must rest on it, i.e. skin right at the rim is hidden behind
    // the eyeball across the eye's width (where the eyeball is only seen deep in a socket behind
    // the lids, the rim is the lids' own and the convention does not say where the ring is).
    std::vector<char> partRim;
    const auto [onEyeball, onEyeballSpan] = rimOf(true, partRim);
    if (onEyeball.empty() || onEyeballSpan < 0.5 * span) {
      out.why = "the lids do not rest on the eyeball seen through them";
      return out;
    }
    // The whole rim run that holds the rim on the eyeball.
    std::vector<char> inBest(static_cast<size_t>(nv), 0);
    for (const int v : best) inBest[static_cast<size_t>(v)] = 1;
    if (!inBest[static_cast<size_t>(onEyeball[0])]) {
      out.why = "the rim on the eyeball is not the lids' rim";
      return out;
    }
  }
  if (best.size() < 6) {
    out.why = "no lid rim near the carried ring";
    return out;
  }
  int lo = best[0], hi = best[0];
  double yLo = V(best[0], 1), yHi = yLo;
  for (const int v : best) {
    if (V(v, 0) < V(lo, 0)) lo = v;
    if (V(v, 0) > V(hi, 0)) hi = v;
    yLo = std::min(yLo, V(v, 1));
    yHi = std::max(yHi, V(v, 1));
  }
  const double x0 = V(lo, 0), x1 = V(hi, 0);
  if (x1 - x0 < 0.5 * span || x1 - x0 > 1.8 * span) {
    out.why = "the rim is not one eye's width";
    return out;
  }
  if (yHi - yLo > x1 - x0) {
    out.why = "the rim is higher than it is wide";
    return out;
  }
  // Upper or lower lid: above or below the corner-to-corner line where clearly so, else where
  // the rim vertex's other visible neighbours lie (a closed eye's lids meet on that line).
  std::vector<int> upperRim, lowerRim;
  for (const int v : best) {
    const double off =
        V(v, 1) - V(lo, 1) - (V(v, 0) - V(lo, 0)) / (V(hi, 0) - V(lo, 0)) * (V(hi, 1) - V(lo, 1));
    if (partSeen && std::abs(off) > tau) {
      (off > 0 ? upperRim : lowerRim).push_back(v);
      continue;
    }
    double dy = 0;
    for (const int w : nb[static_cast<size_t>(v)])
      if (win[static_cast<size_t>(w)] && seen[static_cast<size_t>(w)] == kVisible &&
          !rim[static_cast<size_t>(w)])
        dy += V(w, 1) - V(v, 1);
    if (dy > 0) upperRim.push_back(v);
    if (dy < 0) lowerRim.push_back(v);
  }
  const auto projected = [&](int a, int b) {
    return std::hypot(V(a, 0) - V(b, 0), V(a, 1) - V(b, 1));
  };
  // The visible skin within `rings` edges of v.
  const auto around = [&](int v, int rings) {
    std::vector<int> ring = {v}, frontier = {v}, next;
    for (int r = 0; r < rings; ++r) {
      next.clear();
      for (const int a : frontier)
        for (const int b : nb[static_cast<size_t>(a)])
          if (win[static_cast<size_t>(b)] && seen[static_cast<size_t>(b)] == kVisible &&
              std::find(ring.begin(), ring.end(), b) == ring.end())
            ring.push_back(b), next.push_back(b);
      frontier.swap(next);
    }
    return ring;
  };
  const auto nearestInX = [&](const std::vector<int>& side, double x) {
    int v = -1;
    for (const int w : side)
      if (v < 0 || std::abs(V(w, 0) - x) < std::abs(V(v, 0) - x)) v = w;
    return v >= 0 && std::abs(V(v, 0) - x) < 0.15 * (x1 - x0) ? v : -1;
  };
  // The frontmost visible vertex at v's place in the front view.
  const auto frontmost = [&](int v) {
    int f = v;
    for (const int w : around(v, 2))
      if (projected(w, v) < tau && V(w, 2) > V(f, 2)) f = w;
    return f;
  };
  // The nearest visible vertex (front view) to v that lies clearly above (sign +1) or below
  // (−1) the height yLine, within a few rows of v.
  const auto beyond = [&](int v, double x, double yLine, double sign) {
    int f = -1;
    const auto cost = [&](int w) { return sign * (V(w, 1) - yLine) + std::abs(V(w, 0) - x); };
    for (const int w : around(v, 3))
      if (sign * (V(w, 1) - yLine) > tau && std::abs(V(w, 0) - x) < h &&
          (f < 0 || cost(w) < cost(f)))
        f = w;
    return f;
  };
  out.closed = !partSeen;
  out.cornerLo = lo;
  out.cornerHi = hi;
  for (const bool up : {true, false}) {
    const std::vector<double>& shares = up ? in.upperShares : in.lowerShares;
    std::vector<int>& pts = up ? out.upper : out.lower;
    for (const double s : shares) {
      const double x = x0 + s * (x1 - x0);
      const int u = nearestInX(upperRim, x), l = nearestInX(lowerRim, x);
      if (u < 0 || l < 0) {
        out.why = "a lid has no rim at " + std::to_string(static_cast<int>(100 * s)) + " %";
        return out;
      }
      int p = -1;
      if (!out.closed)
        p = frontmost(up ? u : l);
      else
        p = up ? beyond(u, x, V(u, 1), 1) : beyond(l, x, V(u, 1), -1);
      if (p < 0) {
        out.why = "no vertex row beside the closure line";
        return out;
      }
      pts.push_back(p);
    }
  }
  if (out.closed) {
    const int u = nearestInX(upperRim, (x0 + x1) / 2);
    if (u >= 0) out.pupil = frontmost(u);
  }
  // A ring whose points share vertices is not one (the cage needs distinct feature points).
  std::vector<int> all = out.upper;
  all.insert(all.end(), out.lower.begin(), out.lower.end());
  all.push_back(lo);
  all.push_back(hi);
  if (out.pupil >= 0) all.push_back(out.pupil);
  std::sort(all.begin(), all.end());
  if (std::adjacent_find(all.begin(), all.end()) != all.end()) {
    out.why = "two ring points fall on one vertex";
    return out;
  }
  out.found = true;
  return out;
}

}  // namespace calibrate
