#pragma once
// Nearest-hit ray casting against a SceneGeometry (triangles and spheres)
// through a binned-SAH BVH (bvh.hpp). The caster copies what it needs out of
// the geometry at construction, in leaf order, so a cast touches one packed
// array and the node array; the geometry may be discarded afterwards.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/sim/bvh.hpp"
#include "forestinv/sim/scene_geometry.hpp"

namespace forestinv::sim {

struct RayHit {
  bool hit = false;
  float range_m = 0;  // distance from the origin along the unit direction
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // unit, on the side facing the origin
  uint32_t tag = 0;                                  // index into SceneGeometry::tags
};

class RayCaster {
 public:
  // Throws Error when a triangle or sphere refers to a vertex or tag that
  // does not exist, or a sphere radius is not positive.
  explicit RayCaster(const SceneGeometry& geometry);

  // The nearest surface along origin + t·unit_direction, 0 < t ≤ max_range_m.
  // Surfaces are two-sided; a ray starting inside a sphere hits its far side.
  // Thread-safe (const, no shared mutable state).
  RayHit Cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& unit_direction,
              float max_range_m) const;

  size_t NumPrimitives() const { return primitives_.size(); }
  size_t NumNodes() const { return nodes_.size(); }
  int BvhDepth() const { return depth_; }

 private:
  // Triangle: p0 = vertex 0, e1/e2 = edges to vertices 1 and 2 (the form
  // Möller–Trumbore wants). Sphere: p0 = centre, e1.x = radius.
  struct PackedPrimitive {
    float p0[3];
    float e1[3];
    float e2[3];
    uint32_t tag;
    uint32_t is_sphere;
    uint32_t pad;  // 48 bytes: four primitives per 3 cache lines, never straddling
  };
  static_assert(sizeof(PackedPrimitive) == 48, "PackedPrimitive is meant to be 48 bytes");

  std::vector<BvhNode> nodes_;
  std::vector<PackedPrimitive> primitives_;  // in BVH leaf order
  int depth_ = 0;
};

}  // namespace forestinv::sim
