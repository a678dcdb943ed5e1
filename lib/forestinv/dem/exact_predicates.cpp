#include "forestinv/dem/exact_predicates.hpp"

#include <algorithm>
#include <cmath>

namespace forestinv::dem {

namespace {

// GCC/Clang's 128-bit integer; __extension__ keeps -Wpedantic quiet about it.
__extension__ typedef __int128 Int128;

int Sign(int64_t v) { return (v > 0) - (v < 0); }
int Sign(Int128 v) { return (v > 0) - (v < 0); }

int64_t ClampToSpan(double v) {
  const double limit = static_cast<double>(GridFrame::kMaxQuerySpan);
  return static_cast<int64_t>(std::llround(std::max(-limit, std::min(limit, v))));
}

}  // namespace

GridFrame::GridFrame(double min_x_m, double min_y_m, double max_x_m, double max_y_m)
    : origin_x_m_(min_x_m), origin_y_m_(min_y_m) {
  const double span_m = std::max({max_x_m - min_x_m, max_y_m - min_y_m, 0.0});
  // Leave a few quanta of room so that rounding cannot push the box's far edge
  // past kMaxInsertSpan.
  quantum_m_ = std::max(kDefaultQuantumM, span_m / static_cast<double>(kMaxInsertSpan - 4));
}

GridPoint GridFrame::ToGrid(double x_m, double y_m) const {
  return {ClampToSpan((x_m - origin_x_m_) / quantum_m_), ClampToSpan((y_m - origin_y_m_) / quantum_m_)};
}

int Orient(const GridPoint& a, const GridPoint& b, const GridPoint& c) {
  // Differences below 2^31 give products below 2^62 and a difference below 2^63.
  return Sign((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

int InCircle(const GridPoint& a, const GridPoint& b, const GridPoint& c, const GridPoint& d) {
  // The 3×3 lifted determinant with d moved to the origin (Guibas & Stolfi 1985).
  const int64_t adx = a.x - d.x, ady = a.y - d.y;
  const int64_t bdx = b.x - d.x, bdy = b.y - d.y;
  const int64_t cdx = c.x - d.x, cdy = c.y - d.y;

  // Floating-point filter. Every difference is exact in double; the products
  // and sums each add at most one rounding, so the error is a small multiple of
  // machine epsilon times the permanent (the determinant with absolute values).
  // The bound below is ~9x Shewchuk's iccerrboundA, safely conservative.
  const double fadx = static_cast<double>(adx), fady = static_cast<double>(ady);
  const double fbdx = static_cast<double>(bdx), fbdy = static_cast<double>(bdy);
  const double fcdx = static_cast<double>(cdx), fcdy = static_cast<double>(cdy);
  const double bc = fbdx * fcdy - fcdx * fbdy, ca = fcdx * fady - fadx * fcdy, ab = fadx * fbdy - fbdx * fady;
  const double alift = fadx * fadx + fady * fady;
  const double blift = fbdx * fbdx + fbdy * fbdy;
  const double clift = fcdx * fcdx + fcdy * fcdy;
  const double det = alift * bc + blift * ca + clift * ab;
  const double permanent = alift * (std::abs(fbdx * fcdy) + std::abs(fcdx * fbdy)) +
                           blift * (std::abs(fcdx * fady) + std::abs(fadx * fcdy)) +
                           clift * (std::abs(fadx * fbdy) + std::abs(fbdx * fady));
  const double bound = 1e-14 * permanent;
  if (det > bound) return 1;
  if (det < -bound) return -1;

  // Exact: differences below 2^27 give lifts and cross terms below 2^55, their
  // products below 2^110 and the sum of three below 2^112, inside int128.
  const Int128 ibc = Int128(bdx) * cdy - Int128(cdx) * bdy;
  const Int128 ica = Int128(cdx) * ady - Int128(adx) * cdy;
  const Int128 iab = Int128(adx) * bdy - Int128(bdx) * ady;
  const Int128 ialift = Int128(adx) * adx + Int128(ady) * ady;
  const Int128 iblift = Int128(bdx) * bdx + Int128(bdy) * bdy;
  const Int128 iclift = Int128(cdx) * cdx + Int128(cdy) * cdy;
  return Sign(ialift * ibc + iblift * ica + iclift * iab);
}

bool StrictlyBetween(const GridPoint& a, const GridPoint& b, const GridPoint& c) {
  // c is between a and b when it projects inside the segment from both ends.
  const int64_t from_a = (c.x - a.x) * (b.x - a.x) + (c.y - a.y) * (b.y - a.y);
  const int64_t from_b = (c.x - b.x) * (a.x - b.x) + (c.y - b.y) * (a.y - b.y);
  return from_a > 0 && from_b > 0;
}

}  // namespace forestinv::dem
