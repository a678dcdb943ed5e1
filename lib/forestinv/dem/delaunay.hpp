#pragma once
// 2-D Delaunay triangulation by incremental Bowyer–Watson insertion (Bowyer
// 1981, Watson 1981) in BRIO/Hilbert order with a visibility walk for point
// location (Devillers, Pion & Teillaud 2002). The convex hull is closed with
// "ghost" triangles that share an infinite vertex, so points outside the hull
// need no super-triangle and the hull triangles are exactly Delaunay.
// Predicates are exact on the GridFrame's integer coordinates; of points that
// snap to the same grid node one is kept (the same one for the same input).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "forestinv/dem/exact_predicates.hpp"

namespace forestinv::dem {

class Delaunay {
 public:
  static constexpr int32_t kInfinite = -1;

  // Vertices counter-clockwise; n[i] is the neighbour across the edge opposite
  // v[i]. A ghost triangle has v[2] == kInfinite and hull edge v[0] → v[1]
  // with the outside of the hull on its left.
  struct Triangle {
    std::array<int32_t, 3> v;
    std::array<int32_t, 3> n;
  };

  // Triangulates `xy` (metres). Fewer than three distinct or only collinear
  // points give no triangles (IsEmpty()); that is not an error.
  explicit Delaunay(const std::vector<Eigen::Vector2d>& xy, uint64_t seed = 1);

  bool IsEmpty() const { return triangles_.empty(); }
  // Triangles, ghosts included: test IsGhost().
  const std::vector<Triangle>& triangles() const { return triangles_; }
  bool IsGhost(int32_t t) const { return triangles_[t].v[2] == kInfinite; }
  size_t NumFiniteTriangles() const;
  // Vertex ids are input indices. A merged duplicate is not a vertex, and no
  // point is when IsEmpty().
  bool IsVertex(int32_t i) const { return is_vertex_[i] != 0; }
  size_t NumVertices() const { return num_vertices_; }
  // Position of input point i on the grid and in metres (snapped to the grid).
  const GridPoint& Vertex(int32_t i) const { return vertices_[i]; }
  Eigen::Vector2d VertexXY(int32_t i) const;
  size_t duplicates_merged() const { return duplicates_merged_; }
  const GridFrame& frame() const { return frame_; }

  // A triangle for the point q: a finite one containing q (its boundary
  // included) or, when q is outside the hull, a ghost whose hull edge has q
  // strictly on its outer side. Walks from `hint` (any triangle index; an
  // invalid one starts at 0). Requires !IsEmpty().
  int32_t Locate(const GridPoint& q, int32_t hint) const;

 private:
  void InsertFirstTriangle(int32_t a, int32_t b, int32_t c);
  // Inserts vertex `p`; returns false (and changes nothing) for a duplicate.
  bool Insert(int32_t p, int32_t* hint);
  bool InConflict(int32_t t, const GridPoint& q) const;

  GridFrame frame_;
  std::vector<GridPoint> vertices_;
  std::vector<uint8_t> is_vertex_;
  std::vector<Triangle> triangles_;
  size_t num_vertices_ = 0, duplicates_merged_ = 0;

  // Scratch for Insert, kept to avoid reallocation per point.
  struct BoundaryEdge {
    int32_t a, b, outer, outer_slot;
  };
  std::vector<uint32_t> mark_;  // per triangle: 2·stamp = in the cavity, 2·stamp+1 = not
  uint32_t stamp_ = 0;
  std::vector<int32_t> cavity_, stack_;
  std::vector<BoundaryEdge> boundary_;
  std::vector<int32_t> edge_from_, edge_to_;  // per vertex (+1 slot for kInfinite)
};

}  // namespace forestinv::dem
