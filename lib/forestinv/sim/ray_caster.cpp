#include "forestinv/sim/ray_caster.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Hits closer than this are ignored: they can only be the surface the ray
// starts on, which a LiDAR never reports.
constexpr float kMinHitRangeM = 1e-5f;
// Barycentric slack: adjacent triangles overlap by this much along their
// shared edge, so float rounding cannot let a ray slip through a mesh seam.
constexpr float kEdgeSlack = 1e-6f;

struct Ray {
  float o[3];
  float d[3];
  float inv_d[3];
};

Ray MakeRay(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction) {
  Ray ray;
  for (int k = 0; k < 3; ++k) {
    ray.o[k] = origin[k];
    ray.d[k] = direction[k];
    // A zero component would give 0·inf = NaN in the slab test when the
    // origin lies on a box face; a tiny stand-in gives the same answer.
    const float dk =
        std::abs(direction[k]) < 1e-20f ? std::copysign(1e-20f, direction[k]) : direction[k];
    ray.inv_d[k] = 1.0f / dk;
  }
  return ray;
}

// Entry distance of the ray into the node's box, or +inf when it misses the
// box or enters it beyond t_max (Kay–Kajiya slabs).
inline float BoxEntry(const BvhNode& node, const Ray& ray, float t_max) {
  float t_enter = 0.0f, t_exit = t_max;
  for (int k = 0; k < 3; ++k) {
    const float t0 = (node.bounds_min[k] - ray.o[k]) * ray.inv_d[k];
    const float t1 = (node.bounds_max[k] - ray.o[k]) * ray.inv_d[k];
    t_enter = std::max(t_enter, std::min(t0, t1));
    t_exit = std::min(t_exit, std::max(t0, t1));
  }
  return t_enter <= t_exit ? t_enter : kInf;
}

inline void Cross(const float* a, const float* b, float* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

inline float Dot(const float* a, const float* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Möller & Trumbore (1997), "Fast, minimum storage ray/triangle intersection".
// Two-sided: the sign of the determinant is not tested.
inline float IntersectTriangle(const float* p0, const float* e1, const float* e2, const Ray& ray) {
  float p[3];
  Cross(ray.d, e2, p);
  const float det = Dot(e1, p);
  if (det == 0.0f) return kInf;  // ray parallel to the plane, or a degenerate triangle
  const float inv_det = 1.0f / det;
  const float s[3] = {ray.o[0] - p0[0], ray.o[1] - p0[1], ray.o[2] - p0[2]};
  const float u = Dot(s, p) * inv_det;
  if (u < -kEdgeSlack || u > 1.0f + kEdgeSlack) return kInf;
  float q[3];
  Cross(s, e1, q);
  const float v = Dot(ray.d, q) * inv_det;
  if (v < -kEdgeSlack || u + v > 1.0f + kEdgeSlack) return kInf;
  return Dot(e2, q) * inv_det;
}

// Nearest root of |o + t·d - c| = r for unit d. The discriminant uses the
// squared distance from the centre to the ray's closest point rather than
// b² - (|o - c|² - r²): for a 5 cm leaf clump 50 m away the latter loses the
// radius in float rounding (Haines et al., Ray Tracing Gems ch. 7).
inline float IntersectSphere(const float* centre, float radius, const Ray& ray) {
  const float oc[3] = {ray.o[0] - centre[0], ray.o[1] - centre[1], ray.o[2] - centre[2]};
  const float b = Dot(oc, ray.d);
  const float l[3] = {oc[0] - b * ray.d[0], oc[1] - b * ray.d[1], oc[2] - b * ray.d[2]};
  const float disc = radius * radius - Dot(l, l);
  if (disc < 0.0f) return kInf;
  const float h = std::sqrt(disc);
  const float t_near = -b - h;
  return t_near > kMinHitRangeM ? t_near : -b + h;
}

struct StackEntry {
  uint32_t node;
  float t_enter;
};

}  // namespace

RayCaster::RayCaster(const SceneGeometry& geometry) {
  const size_t num_triangles = geometry.triangles.size();
  const size_t num_spheres = geometry.spheres.size();
  if (geometry.triangle_tags.size() != num_triangles ||
      geometry.sphere_tags.size() != num_spheres) {
    throw Error("RayCaster: scene geometry needs one tag per triangle and per sphere");
  }
  const auto num_vertices = static_cast<int64_t>(geometry.vertices.size());
  const size_t num_tags = geometry.tags.size();
  std::vector<Aabb> boxes(num_triangles + num_spheres);
  for (size_t i = 0; i < num_triangles; ++i) {
    const Eigen::Vector3i& t = geometry.triangles[i];
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= num_vertices) {
        throw Error("RayCaster: triangle " + std::to_string(i) + " refers to vertex " +
                    std::to_string(t[k]) + " of " + std::to_string(num_vertices));
      }
      boxes[i].Grow(geometry.vertices[t[k]]);
    }
    if (geometry.triangle_tags[i] >= num_tags) {
      throw Error("RayCaster: triangle " + std::to_string(i) + " has tag " +
                  std::to_string(geometry.triangle_tags[i]) + " of " + std::to_string(num_tags));
    }
  }
  for (size_t i = 0; i < num_spheres; ++i) {
    const Eigen::Vector4f& s = geometry.spheres[i];
    if (!(s.w() > 0)) {
      throw Error("RayCaster: sphere " + std::to_string(i) + " has radius " +
                  std::to_string(s.w()));
    }
    if (geometry.sphere_tags[i] >= num_tags) {
      throw Error("RayCaster: sphere " + std::to_string(i) + " has tag " +
                  std::to_string(geometry.sphere_tags[i]) + " of " + std::to_string(num_tags));
    }
    Aabb& box = boxes[num_triangles + i];
    box.min = s.head<3>().array() - s.w();
    box.max = s.head<3>().array() + s.w();
  }

  Bvh bvh = BuildBvh(boxes);
  nodes_ = std::move(bvh.nodes);
  depth_ = bvh.depth;
  primitives_.resize(bvh.primitive_order.size());
  for (size_t slot = 0; slot < primitives_.size(); ++slot) {
    const uint32_t index = bvh.primitive_order[slot];
    PackedPrimitive& p = primitives_[slot];
    p = PackedPrimitive{};
    if (index < num_triangles) {
      const Eigen::Vector3i& t = geometry.triangles[index];
      const Eigen::Vector3f& a = geometry.vertices[t[0]];
      const Eigen::Vector3f e1 = geometry.vertices[t[1]] - a;
      const Eigen::Vector3f e2 = geometry.vertices[t[2]] - a;
      for (int k = 0; k < 3; ++k) {
        p.p0[k] = a[k];
        p.e1[k] = e1[k];
        p.e2[k] = e2[k];
      }
      p.tag = geometry.triangle_tags[index];
      p.is_sphere = 0;
    } else {
      const Eigen::Vector4f& s = geometry.spheres[index - num_triangles];
      for (int k = 0; k < 3; ++k) p.p0[k] = s[k];
      p.e1[0] = s.w();
      p.tag = geometry.sphere_tags[index - num_triangles];
      p.is_sphere = 1;
    }
  }
}

RayHit RayCaster::Cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& unit_direction,
                       float max_range_m) const {
  RayHit out;
  if (nodes_.empty() || !(max_range_m > 0)) return out;
  const Ray ray = MakeRay(origin, unit_direction);
  float t_best = max_range_m;
  int64_t best = -1;

  // Depth-first, nearer child first; entries remember their entry distance so
  // subtrees behind the current best hit are dropped without a box test.
  StackEntry stack[kBvhMaxDepth + 1];
  int top = 0;
  uint32_t node_index = 0;
  if (BoxEntry(nodes_[0], ray, t_best) == kInf) return out;
  for (;;) {
    const BvhNode& node = nodes_[node_index];
    if (node.count > 0) {
      const PackedPrimitive* prim = primitives_.data() + node.first;
      for (uint32_t i = 0; i < node.count; ++i, ++prim) {
        const float t = prim->is_sphere ? IntersectSphere(prim->p0, prim->e1[0], ray)
                                        : IntersectTriangle(prim->p0, prim->e1, prim->e2, ray);
        if (t > kMinHitRangeM && t <= t_best) {
          t_best = t;
          best = static_cast<int64_t>(node.first + i);
        }
      }
    } else {
      const uint32_t left = node.first;
      // Whichever child the ray enters, its own children (or primitives)
      // come next: ask for both now so the two memory fetches overlap with
      // the box tests instead of stalling one after the other.
      for (uint32_t c = left; c <= left + 1; ++c) {
        const BvhNode& child = nodes_[c];
        if (child.count == 0) {
          __builtin_prefetch(&nodes_[child.first]);
        } else {
          __builtin_prefetch(&primitives_[child.first]);
        }
      }
      float t_left = BoxEntry(nodes_[left], ray, t_best);
      float t_right = BoxEntry(nodes_[left + 1], ray, t_best);
      uint32_t near = left, far = left + 1;
      if (t_right < t_left) {
        std::swap(t_left, t_right);
        std::swap(near, far);
      }
      if (t_left != kInf) {
        if (t_right != kInf) stack[top++] = {far, t_right};
        node_index = near;
        continue;
      }
    }
    // Pop the next subtree that can still hold something nearer than t_best.
    bool found = false;
    while (top > 0) {
      const StackEntry e = stack[--top];
      if (e.t_enter <= t_best) {
        node_index = e.node;
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  if (best < 0) return out;

  const PackedPrimitive& p = primitives_[static_cast<size_t>(best)];
  Eigen::Vector3f normal;
  if (p.is_sphere) {
    const Eigen::Vector3f centre(p.p0[0], p.p0[1], p.p0[2]);
    normal = (origin + t_best * unit_direction - centre).normalized();
  } else {
    const Eigen::Vector3f e1(p.e1[0], p.e1[1], p.e1[2]);
    const Eigen::Vector3f e2(p.e2[0], p.e2[1], p.e2[2]);
    normal = e1.cross(e2).normalized();
  }
  if (normal.dot(unit_direction) > 0) normal = -normal;
  out.hit = true;
  out.range_m = t_best;
  out.normal = normal;
  out.tag = p.tag;
  return out;
}

}  // namespace forestinv::sim
