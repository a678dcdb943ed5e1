#include "forestinv/sim/scene_geometry.hpp"

namespace forestinv::sim {

uint32_t SceneGeometry::AddTag(const SurfaceTag& tag) {
  tags.push_back(tag);
  return static_cast<uint32_t>(tags.size() - 1);
}

int SceneGeometry::AddVertex(const Eigen::Vector3f& v) {
  vertices.push_back(v);
  return static_cast<int>(vertices.size() - 1);
}

void SceneGeometry::AddIndexedTriangle(int a, int b, int c, uint32_t tag) {
  triangles.emplace_back(a, b, c);
  triangle_tags.push_back(tag);
}

void SceneGeometry::AddTriangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                const Eigen::Vector3f& c, uint32_t tag) {
  const int i = AddVertex(a);
  AddVertex(b);
  AddVertex(c);
  AddIndexedTriangle(i, i + 1, i + 2, tag);
}

void SceneGeometry::AddSphere(const Eigen::Vector3f& centre, float radius, uint32_t tag) {
  spheres.emplace_back(centre.x(), centre.y(), centre.z(), radius);
  sphere_tags.push_back(tag);
}

void SceneGeometry::Append(const SceneGeometry& other) {
  const int vertex_offset = static_cast<int>(vertices.size());
  const uint32_t tag_offset = static_cast<uint32_t>(tags.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  tags.insert(tags.end(), other.tags.begin(), other.tags.end());
  for (size_t i = 0; i < other.triangles.size(); ++i) {
    triangles.push_back(other.triangles[i].array() + vertex_offset);
    triangle_tags.push_back(other.triangle_tags[i] + tag_offset);
  }
  spheres.insert(spheres.end(), other.spheres.begin(), other.spheres.end());
  for (uint32_t t : other.sphere_tags) sphere_tags.push_back(t + tag_offset);
}

}  // namespace forestinv::sim
