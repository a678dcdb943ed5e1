#include "forestinv/odometry/keyframe_clouds.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <utility>

#include "forestinv/core/error.hpp"

namespace forestinv::odometry {

namespace {

constexpr float kUnits = 32767.0f;  // stored units of the largest coordinate

std::string Reason() { return errno != 0 ? std::strerror(errno) : "I/O error"; }

// All `bytes` at `offset` through pread or pwrite (`io`), however many calls
// it takes; false on an error or an early end (errno says which, 0 for the end).
template <class Io>
bool Transfer(Io io, int fd, char* data, size_t bytes, uint64_t offset) {
  for (size_t done = 0; done < bytes;) {
    errno = 0;
    const ssize_t n = io(fd, data + done, bytes - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

KeyframeClouds::KeyframeClouds(const std::string& spill_dir) : spill_dir_(spill_dir) {
  if (spill_dir.empty()) return;
  fd_ = ::open(spill_dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
  if (fd_ < 0 && (errno == EOPNOTSUPP || errno == EISDIR || errno == EINVAL)) {
    // A file system without unnamed files: a named one, unlinked at once.
    std::string name = spill_dir + "/.keyframe-clouds-XXXXXX";
    fd_ = ::mkostemp(name.data(), O_CLOEXEC);
    if (fd_ >= 0) ::unlink(name.c_str());
  }
  if (fd_ < 0) throw Error(spill_dir + ": cannot make the keyframe clouds' spill file (" + Reason() + ")");
}

KeyframeClouds::~KeyframeClouds() {
  if (fd_ >= 0) ::close(fd_);
}

KeyframeClouds::KeyframeClouds(KeyframeClouds&& other) noexcept
    : frames_(std::move(other.frames_)), memory_(std::move(other.memory_)), fd_(std::exchange(other.fd_, -1)),
      spill_dir_(std::move(other.spill_dir_)), stored_bytes_(std::exchange(other.stored_bytes_, 0)) {}

KeyframeClouds& KeyframeClouds::operator=(KeyframeClouds&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    frames_ = std::move(other.frames_);
    memory_ = std::move(other.memory_);
    fd_ = std::exchange(other.fd_, -1);
    spill_dir_ = std::move(other.spill_dir_);
    stored_bytes_ = std::exchange(other.stored_bytes_, 0);
  }
  return *this;
}

void KeyframeClouds::Add(int64_t stamp_ns, const Eigen::Isometry3d& world_from_body,
                         const std::vector<Eigen::Vector3f>& points_body) {
  float largest = 0;
  for (const auto& p : points_body) {
    if (!p.allFinite()) throw Error("odometry: a keyframe cloud point is not finite");
    largest = std::max(largest, p.cwiseAbs().maxCoeff());
  }
  Frame f;
  f.stamp_ns = stamp_ns;
  f.world_from_body = world_from_body;
  f.count = points_body.size();
  f.step = largest > 0 ? largest / kUnits : 1.0f;
  std::vector<int16_t> units(3 * points_body.size());
  for (size_t i = 0; i < points_body.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const float u = std::clamp(std::round(points_body[i][a] / f.step), -kUnits, kUnits);
      units[3 * i + static_cast<size_t>(a)] = static_cast<int16_t>(u);
    }
  }
  const size_t bytes = units.size() * sizeof(int16_t);
  if (fd_ < 0) {
    memory_.push_back(std::move(units));
  } else {
    f.offset = stored_bytes_;
    char* data = reinterpret_cast<char*>(units.data());
    if (!Transfer(::pwrite, fd_, data, bytes, f.offset)) {
      throw Error(spill_dir_ + ": cannot write the keyframe clouds' spill file (" + Reason() + ")");
    }
  }
  stored_bytes_ += bytes;
  frames_.push_back(f);
}

std::vector<Eigen::Vector3f> KeyframeClouds::Points(size_t k) const {
  const Frame& f = frames_.at(k);
  std::vector<int16_t> read;
  const int16_t* units = nullptr;
  if (fd_ < 0) {
    units = memory_[k].data();
  } else {
    read.resize(3 * f.count);
    char* data = reinterpret_cast<char*>(read.data());
    if (!Transfer(::pread, fd_, data, read.size() * sizeof(int16_t), f.offset)) {
      throw Error(spill_dir_ + ": cannot read back the keyframe clouds' spill file (" + Reason() + ")");
    }
    units = read.data();
  }
  std::vector<Eigen::Vector3f> points(f.count);
  for (size_t i = 0; i < f.count; ++i) {
    const int16_t* u = units + 3 * i;
    points[i] = Eigen::Vector3f(static_cast<float>(u[0]), static_cast<float>(u[1]), static_cast<float>(u[2])) * f.step;
  }
  return points;
}

}  // namespace forestinv::odometry
