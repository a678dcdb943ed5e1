#include "forestinv/config/sim_platform_options.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace forestinv::config {
namespace {

// The message Check() gives, or "" when it passes.
template <class Options>
std::string Why(const Options& options) {
  std::string why;
  return options.Check(&why) ? "" : why;
}

template <class Options>
void ExpectRejected(const std::function<void(Options&)>& spoil, const std::string& key) {
  Options o;
  spoil(o);
  const std::string why = Why(o);
  EXPECT_EQ(why.rfind(key + ": must be", 0), 0u) << "key " << key << ", got \"" << why << "\"";
}

TEST(SimPlatformOptionsTest, DefaultsPass) {
  EXPECT_EQ(Why(PlatformOptions{}), "");
  EXPECT_EQ(Why(ImuSimOptions{}), "");
  PlatformOptions backpack;
  backpack.kind = "backpack";
  backpack.path = "transect";
  backpack.still_start_s = 0;
  EXPECT_EQ(Why(backpack), "");
}

TEST(SimPlatformOptionsTest, PlatformRejectsBadValuesNamingTheKey) {
  using F = std::function<void(PlatformOptions&)>;
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.kind = "drone"; }), "kind");
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.path = "spiral"; }), "path");
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.speed_m_s = 0; }), "speed_m_s");
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.speed_m_s = -1; }), "speed_m_s");
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.speed_m_s = NAN; }), "speed_m_s");
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.still_start_s = -1; }), "still_start_s");
  ExpectRejected<PlatformOptions>(F([](auto& o) {
                                    o.still_start_s = 5;
                                    o.duration_s = 4;
                                  }),
                                  "duration_s");
  ExpectRejected<PlatformOptions>(F([](auto& o) {
                                    o.still_start_s = 5;
                                    o.duration_s = 5;
                                  }),
                                  "duration_s");
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.sensor_height_m = 0; }), "sensor_height_m");
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.bump_amplitude_deg = -1; }),
                                  "bump_amplitude_deg");
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.bob_amplitude_m = 2; }), "bob_amplitude_m");
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.step_frequency_hz = 0; }), "step_frequency_hz");
  ExpectRejected<PlatformOptions>(F([](auto& o) { o.path_inset_m = -0.5; }), "path_inset_m");
}

TEST(SimPlatformOptionsTest, ImuRejectsBadValuesNamingTheKey) {
  using F = std::function<void(ImuSimOptions&)>;
  ExpectRejected<ImuSimOptions>(F([](auto& o) { o.rate_hz = 0; }), "rate_hz");
  ExpectRejected<ImuSimOptions>(F([](auto& o) { o.accel_unit = "ft/s2"; }), "accel_unit");
  ExpectRejected<ImuSimOptions>(F([](auto& o) { o.gyro_noise_rad_s_sqrt_hz = -1e-4; }),
                                "gyro_noise_rad_s_sqrt_hz");
  ExpectRejected<ImuSimOptions>(F([](auto& o) { o.accel_bias_walk_m_s3_sqrt_hz = NAN; }),
                                "accel_bias_walk_m_s3_sqrt_hz");
  ExpectRejected<ImuSimOptions>(F([](auto& o) { o.gyro_bias_initial_rad_s = -1; }),
                                "gyro_bias_initial_rad_s");
  ImuSimOptions noise_free;
  noise_free.gyro_noise_rad_s_sqrt_hz = noise_free.accel_noise_m_s2_sqrt_hz = 0;
  noise_free.accel_unit = "g";
  EXPECT_EQ(Why(noise_free), "");
}

}  // namespace
}  // namespace forestinv::config
