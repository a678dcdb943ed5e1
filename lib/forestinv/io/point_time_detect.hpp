#pragma once
// Per-point time in a PointCloud2 (see pointcloud2_decode.hpp): which field
// holds it, by the driver's convention or its name, and which unit (s, ms, µs,
// ns) and reference (relative to the header stamp, absolute on its clock, or
// on the sensor's own clock) its values fit, because drivers disagree with
// their own documentation.
#include <string>
#include <vector>

#include "forestinv/io/pointcloud2_decode.hpp"

namespace forestinv::io {

// The field to read per point as the candidate time, or nullptr (none wanted
// or none present): the earlier layout's, the forced convention's, or the one
// the field names suggest.
const RawPointField* FindPointTimeField(const RawPointCloud2& cloud, const PointCloud2DecodeOptions& options);

// Chooses the time field and how to read it, from the options, an earlier
// scan's layout, the field names and `raw`, the candidate field's values of
// the kept points. Throws Error prefixed with `where` for an unknown forced
// convention or a forced one whose field is absent.
PointTimeLayout ChooseTimeLayout(const RawPointCloud2& cloud, const PointCloud2DecodeOptions& options,
                                 const std::vector<double>& raw, const std::string& where);

}  // namespace forestinv::io
