#include "forestinv/config/cluster_options.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "forestinv/config/config.hpp"
#include "forestinv/config/option_visitor.hpp"
#include "forestinv/core/error.hpp"

namespace forestinv::config {
namespace {

std::string Why(const ClusterOptions& o) {
  std::string why;
  return o.Check(&why) ? "" : why;
}

void ExpectRejected(const std::function<void(ClusterOptions&)>& spoil, const std::string& key) {
  ClusterOptions o;
  spoil(o);
  const std::string why = Why(o);
  EXPECT_EQ(why.rfind(key + ": must be", 0), 0u) << "key " << key << ", got \"" << why << "\"";
}

TEST(ClusterOptionsTest, DefaultsPassAndBandHoldsBreastHeight) {
  const ClusterOptions o;
  EXPECT_EQ(Why(o), "");
  // The split test and the fit stage look at breast height: it must be clustered.
  EXPECT_LT(o.band_min_height_m, 1.3);
  EXPECT_GT(o.band_max_height_m, 1.3);
  EXPECT_GE(o.max_base_height_m, o.band_min_height_m);
}

TEST(ClusterOptionsTest, RejectsBadValuesNamingTheKey) {
  using F = std::function<void(ClusterOptions&)>;
  ExpectRejected(F([](auto& o) { o.eps_m = 0; }), "eps_m");
  ExpectRejected(F([](auto& o) { o.eps_m = NAN; }), "eps_m");
  ExpectRejected(F([](auto& o) { o.eps_m = INFINITY; }), "eps_m");
  ExpectRejected(F([](auto& o) { o.min_points = 0; }), "min_points");
  ExpectRejected(F([](auto& o) { o.band_min_height_m = NAN; }), "band_min_height_m");
  ExpectRejected(F([](auto& o) { o.band_max_height_m = o.band_min_height_m; }), "band_max_height_m");
  ExpectRejected(F([](auto& o) { o.max_base_height_m = o.band_min_height_m - 0.1; }), "max_base_height_m");
  ExpectRejected(F([](auto& o) { o.min_cluster_points = 0; }), "min_cluster_points");
  ExpectRejected(F([](auto& o) { o.min_height_span_m = -0.1; }), "min_height_span_m");
  ExpectRejected(F([](auto& o) { o.min_height_span_m = 2.5; }), "min_height_span_m");
  ExpectRejected(F([](auto& o) { o.base_slice_m = 0; }), "base_slice_m");
  ExpectRejected(F([](auto& o) { o.split_slice_step_m = -1; }), "split_slice_step_m");
  ExpectRejected(F([](auto& o) { o.split_slice_thickness_m = 0; }), "split_slice_thickness_m");
  ExpectRejected(F([](auto& o) { o.split_min_slice_points = 5; }), "split_min_slice_points");
  ExpectRejected(F([](auto& o) { o.split_min_rms_m = -0.01; }), "split_min_rms_m");
  ExpectRejected(F([](auto& o) { o.split_max_rms_ratio = 0; }), "split_max_rms_ratio");
  ExpectRejected(F([](auto& o) { o.split_max_rms_ratio = 1.5; }), "split_max_rms_ratio");
  ExpectRejected(F([](auto& o) { o.split_min_radius_m = 0; }), "split_min_radius_m");
  ExpectRejected(F([](auto& o) { o.split_max_radius_m = o.split_min_radius_m; }), "split_max_radius_m");
  ExpectRejected(F([](auto& o) { o.split_min_votes = 0; }), "split_min_votes");
  ExpectRejected(F([](auto& o) { o.split_max_stems = 0; }), "split_max_stems");
  ExpectRejected(F([](auto& o) { o.split_max_stems = 5; }), "split_max_stems");
  ExpectRejected(F([](auto& o) { o.merge_max_gap_m = -1; }), "merge_max_gap_m");
  ExpectRejected(F([](auto& o) { o.merge_max_overlap_m = NAN; }), "merge_max_overlap_m");
  ExpectRejected(F([](auto& o) { o.merge_max_offset_m = -0.1; }), "merge_max_offset_m");
  ExpectRejected(F([](auto& o) { o.merge_max_angle_deg = 91; }), "merge_max_angle_deg");
}

TEST(ClusterOptionsTest, ConfigSectionNamesClusterKeys) {
  const auto error_of = [](const nlohmann::json& j) {
    try {
      Config::FromJson(j);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of({{"cluster", {{"eps_m", 0}}}}), "cluster.eps_m: must be > 0");
  EXPECT_EQ(error_of({{"cluster", {{"tolerence_m", 0.1}}}}), "cluster.tolerence_m: unknown key");
  EXPECT_EQ(error_of({{"cluster", {{"min_points", 2.5}}}}).rfind("cluster.min_points: expected an integer", 0), 0u);
  const Config c = Config::FromJson({{"cluster", {{"eps_m", 0.2}, {"max_base_height_m", 2.0}}}});
  EXPECT_DOUBLE_EQ(c.cluster.eps_m, 0.2);
  EXPECT_DOUBLE_EQ(c.cluster.max_base_height_m, 2.0);
  EXPECT_EQ(c.cluster.min_points, ClusterOptions().min_points);
  // Every key is listed for --print-config.
  size_t keys = 0;
  for (const auto& [key, help] : ConfigKeyHelp()) keys += key.rfind("cluster.", 0) == 0 && !help.empty();
  EXPECT_EQ(keys, ToJson(ClusterOptions()).size());
  EXPECT_GE(keys, 20u);
}

}  // namespace
}  // namespace forestinv::config
