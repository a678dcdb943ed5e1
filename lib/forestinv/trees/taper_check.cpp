#include "forestinv/trees/taper_check.hpp"

#include <cmath>
#include <cstdio>

namespace forestinv::trees {

namespace {

// Weighted line through the used slices; a single slice is a flat line.
void FitLine(const std::vector<TaperSlice>& slices, const std::vector<bool>& used, double* r0,
             double* slope) {
  double w = 0, mo = 0, mr = 0;
  for (size_t i = 0; i < slices.size(); ++i) {
    if (!used[i]) continue;
    w += slices[i].weight;
    mo += slices[i].weight * slices[i].offset_m;
    mr += slices[i].weight * slices[i].radius_m;
  }
  mo /= w;
  mr /= w;
  double soo = 0, sor = 0;
  for (size_t i = 0; i < slices.size(); ++i) {
    if (!used[i]) continue;
    soo += slices[i].weight * (slices[i].offset_m - mo) * (slices[i].offset_m - mo);
    sor += slices[i].weight * (slices[i].offset_m - mo) * (slices[i].radius_m - mr);
  }
  *slope = soo > 1e-12 ? sor / soo : 0.0;
  *r0 = mr - *slope * mo;
}

std::string Mm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", m * 1e3);
  return buf;
}

}  // namespace

TaperFit FitTaper(const std::vector<TaperSlice>& slices, double max_residual_m, double max_slope) {
  TaperFit fit;
  fit.used.assign(slices.size(), false);
  for (size_t i = 0; i < slices.size(); ++i) fit.used[i] = slices[i].weight > 0;
  auto count = [&] {
    int n = 0;
    for (bool u : fit.used) n += u ? 1 : 0;
    return n;
  };
  while (count() > 0) {
    FitLine(slices, fit.used, &fit.radius_at_zero_m, &fit.slope);
    size_t worst = 0;
    double worst_res = -1;
    for (size_t i = 0; i < slices.size(); ++i) {
      if (!fit.used[i]) continue;
      const double res =
          std::abs(slices[i].radius_m - (fit.radius_at_zero_m + fit.slope * slices[i].offset_m));
      if (res > worst_res) {
        worst_res = res;
        worst = i;
      }
    }
    fit.max_residual_m = worst_res;
    const bool off_line = worst_res > max_residual_m;
    const bool too_steep = std::abs(fit.slope) > max_slope;
    if (!off_line && !too_steep) break;
    const int n = count();
    if (n >= 3) {
      fit.reason += (fit.reason.empty() ? "" : "; ") + std::string("slice at ") + Mm(slices[worst].offset_m) +
                    " off the taper line by " + Mm(worst_res);
      fit.used[worst] = false;
    } else if (n == 2 && too_steep) {
      // Two slices disagreeing too much for one stem: keep the better-supported one.
      std::vector<size_t> pair;
      for (size_t i = 0; i < slices.size(); ++i) {
        if (fit.used[i]) pair.push_back(i);
      }
      const size_t drop = slices[pair[0]].weight >= slices[pair[1]].weight ? pair[1] : pair[0];
      fit.reason += (fit.reason.empty() ? "" : "; ") + std::string("two slices imply a taper of ") +
                    Mm(std::abs(fit.slope)) + "/m; kept the one with more inliers";
      fit.used[drop] = false;
    } else {
      break;
    }
  }
  fit.num_used = count();
  fit.valid = fit.num_used > 0;
  if (fit.num_used == 1) {
    for (size_t i = 0; i < slices.size(); ++i) {
      if (fit.used[i]) fit.radius_at_zero_m = slices[i].radius_m;
    }
    fit.slope = 0;
    fit.max_residual_m = 0;
  }
  return fit;
}

}  // namespace forestinv::trees
