#pragma once
// A point cloud with double-precision coordinates (maps may be georeferenced,
// e.g. UTM eastings of 6e5 m, where float loses centimetres) and any number of
// named per-point fields (intensity, time_offset_ns, ring, label, tree_id,
// height_m, ...). Each field remembers the storage type it should be written
// with, so writers can keep it faithfully.
#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace forestinv {

enum class FieldType : uint8_t { kUInt8, kInt8, kUInt16, kInt16, kUInt32, kInt32, kFloat32, kFloat64 };

// Size in bytes of one value of the type.
int FieldTypeSize(FieldType type);
// "uint8", "float32", ...
const char* FieldTypeName(FieldType type);

struct PointField {
  std::string name;
  FieldType type = FieldType::kFloat32;
  std::vector<double> values;  // one value per point
};

class PointCloud {
 public:
  std::vector<Eigen::Vector3d> xyz;

  size_t size() const { return xyz.size(); }
  bool empty() const { return xyz.empty(); }

  bool HasField(const std::string& name) const { return FindField(name) != nullptr; }
  const PointField* FindField(const std::string& name) const;
  PointField* FindField(const std::string& name);
  // The field's values; throws Error if it does not exist.
  const std::vector<double>& Field(const std::string& name) const;
  // Returns the field, creating it (filled with `fill`) when missing. The
  // reference stays valid while further fields are added (fields live in a
  // deque); RemoveField invalidates it.
  std::vector<double>& AddField(const std::string& name, FieldType type, double fill = 0.0);
  void RemoveField(const std::string& name);
  const std::deque<PointField>& fields() const { return fields_; }

  void Reserve(size_t n);
  void Clear();
  // Appends point `i` of `other`; fields present in `other` but not here are ignored,
  // fields present here but not in `other` get 0.
  void PushBackFrom(const PointCloud& other, size_t i);
  // Keeps the points whose flag is true, in order.
  void Filter(const std::vector<bool>& keep);
  // Throws Error unless every field has exactly size() values.
  void CheckConsistent() const;

 private:
  std::deque<PointField> fields_;
};

}  // namespace forestinv
