#include "forestinv/dem/delaunay.hpp"

#include <algorithm>
#include <limits>

#include "forestinv/core/error.hpp"
#include "forestinv/dem/spatial_order.hpp"

namespace forestinv::dem {

namespace {

// Rotates a triangle so that its infinite vertex, if any, is v[2] (the form
// IsGhost tests); rotating v and n together keeps the adjacency valid.
void NormaliseGhost(Delaunay::Triangle* t) {
  int j = -1;
  for (int k = 0; k < 3; ++k) {
    if (t->v[k] == Delaunay::kInfinite) j = k;
  }
  if (j < 0 || j == 2) return;
  const int r = (j + 1) % 3;  // new[i] = old[(i + r) % 3] puts old[j] at 2
  const Delaunay::Triangle old = *t;
  for (int i = 0; i < 3; ++i) {
    t->v[i] = old.v[(i + r) % 3];
    t->n[i] = old.n[(i + r) % 3];
  }
}

}  // namespace

Delaunay::Delaunay(const std::vector<Eigen::Vector2d>& xy, uint64_t seed) {
  const size_t n = xy.size();
  // About 2n triangles must stay indexable by int32.
  if (n > static_cast<size_t>(std::numeric_limits<int32_t>::max() / 3)) {
    throw Error("Delaunay: too many points (" + std::to_string(n) + ")");
  }
  is_vertex_.assign(n, 0);
  if (n == 0) return;
  Eigen::Vector2d lo = xy[0], hi = xy[0];
  for (const Eigen::Vector2d& p : xy) {
    if (!p.allFinite()) throw Error("Delaunay: point with a non-finite coordinate");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  frame_ = GridFrame(lo.x(), lo.y(), hi.x(), hi.y());
  vertices_.resize(n);
  for (size_t i = 0; i < n; ++i) vertices_[i] = frame_.ToGrid(xy[i].x(), xy[i].y());

  const std::vector<uint32_t> order = BrioOrder(vertices_, seed);
  // The first triangle: the first point, the next distinct one, and the next
  // one off their line. Points skipped on the way are inserted later.
  const int32_t a = static_cast<int32_t>(order[0]);
  size_t ib = 1;
  while (ib < n && vertices_[order[ib]] == vertices_[a]) ++ib;
  if (ib == n) return;
  const int32_t b = static_cast<int32_t>(order[ib]);
  size_t ic = ib + 1;
  while (ic < n && Orient(vertices_[a], vertices_[b], vertices_[order[ic]]) == 0) ++ic;
  if (ic == n) return;  // all collinear: no triangle exists
  const int32_t c = static_cast<int32_t>(order[ic]);

  triangles_.reserve(2 * n + 4);
  edge_from_.assign(n + 1, -1);
  edge_to_.assign(n + 1, -1);
  InsertFirstTriangle(a, b, c);
  int32_t hint = 0;
  for (size_t k = 1; k < n; ++k) {
    if (k == ib || k == ic) continue;
    if (!Insert(static_cast<int32_t>(order[k]), &hint)) ++duplicates_merged_;
  }
}

void Delaunay::InsertFirstTriangle(int32_t a, int32_t b, int32_t c) {
  if (Orient(vertices_[a], vertices_[b], vertices_[c]) < 0) std::swap(b, c);
  // T0 = (a, b, c) and one ghost per edge, its hull edge reversed: G0 across
  // b→c, G1 across c→a, G2 across a→b. Around the infinite vertex the ghosts
  // form a cycle: n[0] of a ghost is the next one, n[1] the previous one.
  triangles_.push_back({{a, b, c}, {1, 2, 3}});
  triangles_.push_back({{c, b, kInfinite}, {3, 2, 0}});  // G0, next G2, previous G1
  triangles_.push_back({{a, c, kInfinite}, {1, 3, 0}});  // G1, next G0, previous G2
  triangles_.push_back({{b, a, kInfinite}, {2, 1, 0}});  // G2, next G1, previous G0
  for (int32_t v : {a, b, c}) is_vertex_[v] = 1;
  num_vertices_ = 3;
  mark_.assign(triangles_.size(), 0);
}

bool Delaunay::InConflict(int32_t t, const GridPoint& q) const {
  const Triangle& tri = triangles_[t];
  if (tri.v[2] != kInfinite) {
    return InCircle(vertices_[tri.v[0]], vertices_[tri.v[1]], vertices_[tri.v[2]], q) > 0;
  }
  // A ghost's "circumcircle" is the open half-plane outside its hull edge plus
  // the open edge itself: the limit of a circle through the edge whose third
  // point runs off to infinity.
  const GridPoint& a = vertices_[tri.v[0]];
  const GridPoint& b = vertices_[tri.v[1]];
  const int o = Orient(a, b, q);
  return o > 0 || (o == 0 && StrictlyBetween(a, b, q));
}

int32_t Delaunay::Locate(const GridPoint& q, int32_t hint) const {
  int32_t t = (hint >= 0 && static_cast<size_t>(hint) < triangles_.size()) ? hint : 0;
  if (IsGhost(t)) t = triangles_[t].n[2];
  // The edge tested first rotates pseudo-randomly, which is what keeps the
  // stochastic walk from cycling on any triangulation; on a Delaunay one the
  // walk terminates whatever the order.
  uint32_t turn = static_cast<uint32_t>(q.x * 31 + q.y);
  while (true) {
    const Triangle& tri = triangles_[t];
    turn = turn * 1103515245u + 12345u;
    const int start = static_cast<int>((turn >> 16) % 3);
    int32_t next = -1;
    for (int k = 0; k < 3; ++k) {
      const int i = (start + k) % 3;
      if (Orient(vertices_[tri.v[(i + 1) % 3]], vertices_[tri.v[(i + 2) % 3]], q) < 0) {
        next = tri.n[i];
        break;
      }
    }
    if (next < 0) return t;
    if (IsGhost(next)) return next;
    t = next;
  }
}

bool Delaunay::Insert(int32_t p, int32_t* hint) {
  const GridPoint& q = vertices_[p];
  const int32_t start = Locate(q, *hint);
  if (!IsGhost(start)) {
    for (int32_t v : triangles_[start].v) {
      if (vertices_[v] == q) return false;
    }
  }
  // The cavity: every triangle whose circumcircle strictly contains q, grown
  // from the one containing it (the conflict region is connected and star-
  // shaped from q). Its boundary edges, seen from inside, are re-joined to q.
  ++stamp_;
  const uint32_t in = 2 * stamp_, out = 2 * stamp_ + 1;
  cavity_.assign(1, start);
  stack_.assign(1, start);
  boundary_.clear();
  mark_[start] = in;
  while (!stack_.empty()) {
    const int32_t u = stack_.back();
    stack_.pop_back();
    for (int i = 0; i < 3; ++i) {
      const int32_t w = triangles_[u].n[i];
      if (mark_[w] == in) continue;
      if (mark_[w] != out && InConflict(w, q)) {
        mark_[w] = in;
        cavity_.push_back(w);
        stack_.push_back(w);
        continue;
      }
      mark_[w] = out;
      int32_t slot = 0;
      while (triangles_[w].n[slot] != u) ++slot;
      boundary_.push_back({triangles_[u].v[(i + 1) % 3], triangles_[u].v[(i + 2) % 3], w, slot});
    }
  }

  // A cavity of k triangles has k + 2 boundary edges: reuse its slots, append two.
  const auto key = [this](int32_t v) { return v == kInfinite ? vertices_.size() : static_cast<size_t>(v); };
  std::vector<int32_t>& ids = stack_;  // empty now; reused as the new triangles' indices
  for (size_t k = 0; k < boundary_.size(); ++k) {
    int32_t id;
    if (k < cavity_.size()) {
      id = cavity_[k];
    } else {
      id = static_cast<int32_t>(triangles_.size());
      triangles_.push_back({});
    }
    ids.push_back(id);
    const BoundaryEdge& e = boundary_[k];
    triangles_[id] = {{e.a, e.b, p}, {-1, -1, e.outer}};
    triangles_[e.outer].n[e.outer_slot] = id;
    edge_from_[key(e.a)] = id;
    edge_to_[key(e.b)] = id;
  }
  mark_.resize(triangles_.size(), 0);
  for (size_t k = 0; k < boundary_.size(); ++k) {
    Triangle& t = triangles_[ids[k]];
    t.n[0] = edge_from_[key(boundary_[k].b)];  // across b → p
    t.n[1] = edge_to_[key(boundary_[k].a)];    // across p → a
  }
  for (int32_t id : ids) NormaliseGhost(&triangles_[id]);
  *hint = ids.back();
  stack_.clear();
  is_vertex_[p] = 1;
  ++num_vertices_;
  return true;
}

size_t Delaunay::NumFiniteTriangles() const {
  size_t count = 0;
  for (const Triangle& t : triangles_) count += t.v[2] != kInfinite;
  return count;
}

Eigen::Vector2d Delaunay::VertexXY(int32_t i) const {
  return {frame_.ToX(vertices_[i].x), frame_.ToY(vertices_[i].y)};
}

}  // namespace forestinv::dem
