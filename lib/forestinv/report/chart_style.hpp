#pragma once
// Colours and sizes the report's charts share, so the stem map, the charts
// and the HTML legend agree (header only).
#include "forestinv/report/canvas.hpp"

namespace forestinv::report::chart_style {

inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kInk{33, 33, 33};  // axes, text
inline constexpr Rgb kGrid{224, 224, 224};
inline constexpr Rgb kOk{27, 120, 55};        // "ok" trees: green
inline constexpr Rgb kFlagged{230, 120, 0};   // flagged trees: orange
inline constexpr Rgb kFailed{200, 30, 30};    // failed trees: red
inline constexpr Rgb kBar{70, 130, 180};      // histogram bars
inline constexpr Rgb kNodata{238, 238, 238};  // map background without DEM
inline constexpr Rgb kBoundary{30, 60, 200};  // plot boundary
inline constexpr double kTitlePx = 14;
inline constexpr double kLabelPx = 10;

}  // namespace forestinv::report::chart_style
