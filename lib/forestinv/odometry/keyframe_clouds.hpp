#pragma once
// The keyframes of a front-end run and their clouds (the scans since each
// keyframe in its body frame, voxelised: what loop closure registers). The
// clouds are the one part of the odometry that grows with the length of a
// survey rather than with the ground it covers (~65k points per keyframe on
// a MID360, 0.8 MB as floats, a keyframe every metre), so they are kept
// compact and, given a folder, out of memory:
// - each coordinate is stored in 16 bits, in steps of the cloud's largest
//   coordinate / 32767 (0.9 mm at most for points within 30 m, 1.8 mm within
//   60 m; the loop clouds are 5 cm voxels);
// - with a spill folder, the clouds go to an unnamed file there (O_TMPFILE:
//   it never shows in the folder and is gone when the store closes, even
//   after a crash) and are read back when loop closure asks for them.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::odometry {

class KeyframeClouds {
 public:
  // In memory.
  KeyframeClouds() = default;
  // Spilled to an unnamed file in spill_dir (empty: in memory). Throws Error
  // naming the folder when no file can be made there.
  explicit KeyframeClouds(const std::string& spill_dir);
  ~KeyframeClouds();
  KeyframeClouds(KeyframeClouds&& other) noexcept;
  KeyframeClouds& operator=(KeyframeClouds&& other) noexcept;
  KeyframeClouds(const KeyframeClouds&) = delete;
  KeyframeClouds& operator=(const KeyframeClouds&) = delete;

  // Appends a keyframe (stamps increasing). Throws Error when the spill file
  // cannot be written (a full disk) or a point is not finite.
  void Add(int64_t stamp_ns, const Eigen::Isometry3d& world_from_body,
           const std::vector<Eigen::Vector3f>& points_body);

  size_t size() const { return frames_.size(); }
  bool empty() const { return frames_.empty(); }
  int64_t stamp_ns(size_t k) const { return frames_[k].stamp_ns; }
  const Eigen::Isometry3d& world_from_body(size_t k) const { return frames_[k].world_from_body; }
  size_t num_points(size_t k) const { return frames_[k].count; }
  // Keyframe k's cloud as stored (within half a step of what was added).
  // Safe to call from several threads at once.
  std::vector<Eigen::Vector3f> Points(size_t k) const;

  bool spilled() const { return fd_ >= 0; }
  size_t stored_bytes() const { return stored_bytes_; }  // the clouds' bytes, in memory or in the file

 private:
  struct Frame {
    int64_t stamp_ns = 0;
    Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
    size_t count = 0;
    float step = 0;       // metres per unit of the stored coordinates
    uint64_t offset = 0;  // of its coordinates in the spill file (bytes)
  };
  std::vector<Frame> frames_;
  std::vector<std::vector<int16_t>> memory_;  // without a spill file: each cloud's coordinates, x y z per point
  int fd_ = -1;
  std::string spill_dir_;
  size_t stored_bytes_ = 0;
};

}  // namespace forestinv::odometry
