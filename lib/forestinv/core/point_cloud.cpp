#include "forestinv/core/point_cloud.hpp"

#include <algorithm>

#include "forestinv/core/error.hpp"

namespace forestinv {

int FieldTypeSize(FieldType type) {
  switch (type) {
    case FieldType::kUInt8:
    case FieldType::kInt8:
      return 1;
    case FieldType::kUInt16:
    case FieldType::kInt16:
      return 2;
    case FieldType::kUInt32:
    case FieldType::kInt32:
    case FieldType::kFloat32:
      return 4;
    case FieldType::kFloat64:
      return 8;
  }
  return 0;
}

const char* FieldTypeName(FieldType type) {
  switch (type) {
    case FieldType::kUInt8: return "uint8";
    case FieldType::kInt8: return "int8";
    case FieldType::kUInt16: return "uint16";
    case FieldType::kInt16: return "int16";
    case FieldType::kUInt32: return "uint32";
    case FieldType::kInt32: return "int32";
    case FieldType::kFloat32: return "float32";
    case FieldType::kFloat64: return "float64";
  }
  return "?";
}

const PointField* PointCloud::FindField(const std::string& name) const {
  for (const auto& f : fields_) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

PointField* PointCloud::FindField(const std::string& name) {
  for (auto& f : fields_) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

const std::vector<double>& PointCloud::Field(const std::string& name) const {
  const PointField* f = FindField(name);
  if (f == nullptr) throw Error("point cloud has no field '" + name + "'");
  return f->values;
}

std::vector<double>& PointCloud::AddField(const std::string& name, FieldType type, double fill) {
  if (PointField* f = FindField(name)) return f->values;
  fields_.push_back(PointField{name, type, std::vector<double>(xyz.size(), fill)});
  return fields_.back().values;
}

void PointCloud::RemoveField(const std::string& name) {
  fields_.erase(std::remove_if(fields_.begin(), fields_.end(),
                               [&](const PointField& f) { return f.name == name; }),
                fields_.end());
}

void PointCloud::Reserve(size_t n) {
  xyz.reserve(n);
  for (auto& f : fields_) f.values.reserve(n);
}

void PointCloud::Clear() {
  xyz.clear();
  for (auto& f : fields_) f.values.clear();
}

void PointCloud::PushBackFrom(const PointCloud& other, size_t i) {
  xyz.push_back(other.xyz[i]);
  for (auto& f : fields_) {
    const PointField* src = other.FindField(f.name);
    f.values.push_back(src != nullptr ? src->values[i] : 0.0);
  }
}

void PointCloud::Filter(const std::vector<bool>& keep) {
  if (keep.size() != xyz.size()) throw Error("PointCloud::Filter: mask size mismatch");
  size_t out = 0;
  for (size_t i = 0; i < xyz.size(); ++i) {
    if (!keep[i]) continue;
    xyz[out] = xyz[i];
    for (auto& f : fields_) f.values[out] = f.values[i];
    ++out;
  }
  xyz.resize(out);
  for (auto& f : fields_) f.values.resize(out);
}

void PointCloud::CheckConsistent() const {
  for (const auto& f : fields_) {
    if (f.values.size() != xyz.size()) {
      throw Error("point cloud field '" + f.name + "' has " + std::to_string(f.values.size()) +
                  " values for " + std::to_string(xyz.size()) + " points");
    }
  }
}

}  // namespace forestinv
