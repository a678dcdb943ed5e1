// KeyframeClouds: 16-bit clouds within half a step of what was added, the
// same in memory and spilled to an unnamed file that never shows in its
// folder, read back from several threads at once; a folder where no file
// can be made is an error naming it.
#include "forestinv/odometry/keyframe_clouds.hpp"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <filesystem>

#include "forestinv/core/error.hpp"
#include "odometry/random_points.hpp"

namespace forestinv::odometry {
namespace {

namespace fs = std::filesystem;

std::vector<Eigen::Vector3f> Cloud(size_t n, float reach_m, uint32_t seed) {
  return testing::RandomSlab(n, reach_m, 0.1f, seed);
}

Eigen::Isometry3d PoseAt(double x) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, 0.5 * x, 0);
  pose.linear() = Eigen::AngleAxisd(0.1 * x, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return pose;
}

// The largest coordinate error of `back` against `added`.
float WorstError(const std::vector<Eigen::Vector3f>& added, const std::vector<Eigen::Vector3f>& back) {
  EXPECT_EQ(added.size(), back.size());
  float worst = 0;
  for (size_t i = 0; i < std::min(added.size(), back.size()); ++i) {
    worst = std::max(worst, (added[i] - back[i]).cwiseAbs().maxCoeff());
  }
  return worst;
}

class KeyframeCloudsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("forestinv_keyframe_clouds_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(KeyframeCloudsTest, CloudsComeBackWithinHalfAStepInMemoryAndSpilled) {
  KeyframeClouds memory, spilled(dir_.string());
  EXPECT_FALSE(memory.spilled());
  EXPECT_TRUE(spilled.spilled());
  // Reaches 30 m, 60 m and 1 m: a step of reach / 32767 each.
  const std::vector<float> reach{30.0f, 60.0f, 1.0f};
  std::vector<std::vector<Eigen::Vector3f>> added;
  for (size_t k = 0; k < reach.size(); ++k) {
    added.push_back(Cloud(5000 + 100 * k, reach[k], static_cast<uint32_t>(k)));
    added.back()[0] = Eigen::Vector3f(reach[k], -reach[k], 0);  // the largest coordinate is exactly the reach
    for (KeyframeClouds* store : {&memory, &spilled}) {
      store->Add(1000 + static_cast<int64_t>(k), PoseAt(static_cast<double>(k)), added.back());
    }
  }
  // An empty keyframe (a keyframe whose scans were all out of range) too.
  memory.Add(2000, PoseAt(9), {});
  spilled.Add(2000, PoseAt(9), {});
  for (const KeyframeClouds* store : {&memory, &spilled}) {
    ASSERT_EQ(store->size(), 4u);
    size_t points = 0;
    for (size_t k = 0; k < reach.size(); ++k) {
      EXPECT_EQ(store->stamp_ns(k), 1000 + static_cast<int64_t>(k));
      EXPECT_TRUE(store->world_from_body(k).isApprox(PoseAt(static_cast<double>(k))));
      EXPECT_EQ(store->num_points(k), added[k].size());
      const float half_step = 0.5f * reach[k] / 32767.0f;
      const float worst = WorstError(added[k], store->Points(k));
      EXPECT_LE(worst, half_step * 1.01f) << "keyframe " << k;
      EXPECT_GT(worst, 0.5f * half_step) << "keyframe " << k;  // it is quantised, not copied
      points += added[k].size();
    }
    EXPECT_TRUE(store->Points(3).empty());
    EXPECT_EQ(store->stored_bytes(), 6 * points);  // three 16-bit coordinates a point
  }
  for (size_t k = 0; k < reach.size(); ++k) EXPECT_EQ(memory.Points(k), spilled.Points(k));
  // The spill file has no name: the folder stays empty, and nothing is left
  // when the store closes.
  EXPECT_TRUE(fs::is_empty(dir_));
  KeyframeClouds moved = std::move(spilled);
  EXPECT_TRUE(moved.spilled());
  EXPECT_EQ(moved.Points(1), memory.Points(1));
}

TEST_F(KeyframeCloudsTest, SeveralThreadsReadTheSpilledCloudsAtOnce) {
  KeyframeClouds store(dir_.string());
  std::vector<std::vector<Eigen::Vector3f>> added;
  for (uint32_t k = 0; k < 40; ++k) {
    added.push_back(Cloud(2000 + 37 * k, 20.0f, 100 + k));
    store.Add(k, PoseAt(k), added.back());
  }
  std::atomic<int> wrong{0};
  tbb::parallel_for(size_t{0}, size_t{400}, [&](size_t i) {
    const size_t k = (i * 7) % added.size();
    if (WorstError(added[k], store.Points(k)) > 0.5f * 20.0f / 32767.0f * 1.01f) ++wrong;
  });
  EXPECT_EQ(wrong.load(), 0);
}

TEST_F(KeyframeCloudsTest, AFolderWhereNoFileCanBeMadeIsAnErrorNamingIt) {
  const std::string missing = (dir_ / "no-such-folder").string();
  try {
    KeyframeClouds store(missing);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  KeyframeClouds store;
  EXPECT_THROW(store.Add(0, Eigen::Isometry3d::Identity(), {Eigen::Vector3f(0, NAN, 0)}), Error);
  EXPECT_EQ(store.size(), 0u);
}

}  // namespace
}  // namespace forestinv::odometry
