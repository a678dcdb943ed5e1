#pragma once
// The spherical range image a range-image network sees (RangeNet++, Milioto et
// al. 2019; SqueezeSegV3, Xu et al. 2020): each point of a scan, in the LiDAR
// frame, falls into the pixel of its azimuth (columns, 0 at +x turning
// clockwise seen from above, as the networks' papers draw it) and its
// elevation (rows, top = highest), or of its laser ring for ring scanners. A
// pixel keeps the nearest of the points that fall into it — what the sensor
// "sees" there — and its channels x, y, z, range and intensity; a sixth
// channel marks the pixels holding a point.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/core/point_cloud.hpp"

namespace forestinv::segment {

// Channels of a range image, in this order.
enum RangeChannel : int { kChannelX = 0, kChannelY, kChannelZ, kChannelRange, kChannelIntensity, kChannelMask };
inline constexpr int kRangeChannels = 6;

struct RangeImageSpec {
  int rows = 32;
  int cols = 512;
  // Rows span this elevation band (deg), top row = elevation_max_deg; points
  // outside it win no pixel (they are labelled through their neighbours).
  double elevation_min_deg = -7.0;
  double elevation_max_deg = 52.0;
  // Ring scanners (VLP-16, OS1): row = rows − 1 − ring, from the scan's ring
  // field, ring 0 the lowest laser. Without a ring field the elevation band is used.
  bool rows_from_ring = false;

  bool operator==(const RangeImageSpec& o) const {
    return rows == o.rows && cols == o.cols && elevation_min_deg == o.elevation_min_deg &&
           elevation_max_deg == o.elevation_max_deg && rows_from_ring == o.rows_from_ring;
  }
  // "32 x 512, elevation -7..52 deg" or "16 x 1024, rows from ring".
  std::string Describe() const;
  bool Check(std::string* why) const;
};

struct RangeImage {
  int rows = 0, cols = 0;
  // channel-major: channels[(c * rows + r) * cols + col]; raw values (m, 0..255
  // intensity), zero in empty pixels.
  std::vector<float> channels;
  std::vector<int32_t> winner;   // per pixel: the point it shows, −1 when empty
  // Per point: its pixel (r * cols + c); points above or below the elevation
  // band take the nearest row's (they show in no pixel but are labelled from
  // that neighbourhood); −1 for a point without a direction (origin, NaN).
  std::vector<int32_t> pixel;
  std::vector<float> range_m;    // per point
  size_t Pixels() const { return static_cast<size_t>(rows) * static_cast<size_t>(cols); }
  size_t FilledPixels() const;
};

// Projects points (LiDAR frame). `intensity` and `ring` may be empty (then 0 /
// elevation rows); otherwise one value per point. Points at the origin or
// non-finite are left out of the image.
RangeImage ProjectPoints(const std::vector<Eigen::Vector3f>& xyz_lidar_m, const std::vector<float>& intensity,
                         const std::vector<int>& ring, const RangeImageSpec& spec);

// The same for a decoded scan cloud (fields "intensity" and "ring" when present).
RangeImage ProjectScan(const PointCloud& scan_in_lidar, const RangeImageSpec& spec);

}  // namespace forestinv::segment
