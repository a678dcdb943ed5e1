#pragma once
// The range-image network's size, without libtorch: it is stored in the
// model file and read by code that never runs the network.
#include <array>

namespace forestinv::segment {

struct RangeNetShape {
  int in_channels = 6;
  int num_classes = 4;                       // ground, trunk, foliage, other
  std::array<int, 4> widths{16, 32, 64, 64};  // encoder stage widths
  bool ela = true;                           // an ELA block after each encoder stage
  bool operator==(const RangeNetShape& o) const {
    return in_channels == o.in_channels && num_classes == o.num_classes && widths == o.widths && ela == o.ela;
  }
};

}  // namespace forestinv::segment
