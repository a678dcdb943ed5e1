#pragma once
// The simulated world as ray-castable primitives: triangles (terrain, stems,
// branches, logs, rocks, grass blades) and spheres (foliage clumps). Each
// primitive points at a SurfaceTag saying what it is, so every simulated
// return knows its class and tree. Coordinates are metres in the world frame
// (x east, y north, z up), float precision (the scene spans ≤ ~200 m).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/core/semantic_class.hpp"

namespace forestinv::sim {

struct SurfaceTag {
  SemanticClass semantic_class = SemanticClass::kOther;
  int32_t tree_id = -1;       // -1 when the surface belongs to no tree
  float reflectivity = 0.3f;  // Lambertian albedo at the LiDAR wavelength, 0..1
};

struct SceneGeometry {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;   // indices into vertices
  std::vector<uint32_t> triangle_tags;      // one per triangle, index into tags
  std::vector<Eigen::Vector4f> spheres;     // centre x, y, z and radius
  std::vector<uint32_t> sphere_tags;        // one per sphere
  std::vector<SurfaceTag> tags;

  uint32_t AddTag(const SurfaceTag& tag);
  // Adds one triangle with its own three vertices.
  void AddTriangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                   uint32_t tag);
  // Adds a vertex and returns its index (for meshes that share vertices).
  int AddVertex(const Eigen::Vector3f& v);
  void AddIndexedTriangle(int a, int b, int c, uint32_t tag);
  void AddSphere(const Eigen::Vector3f& centre, float radius, uint32_t tag);
  // Appends `other`, re-indexing its vertices and tags.
  void Append(const SceneGeometry& other);
  size_t NumPrimitives() const { return triangles.size() + spheres.size(); }
};

}  // namespace forestinv::sim
