// Time going wrong in an intact bag: a scan stamped before the previous one,
// IMU samples out of order, a stamp far in the future, every message twice,
// the IMU at 10 Hz instead of 200 Hz, the LiDAR on another clock. Made by
// rewriting the simulated survey (RewriteBag).
#include "faults/fault_fixture.hpp"
#include "support/bag_rewrite.hpp"

namespace forestinv::faults {
namespace {

using testing::BagRecord;
using Kind = BagRecord::Kind;

class TimingFaultTest : public FaultTest {
 protected:
  std::string Rewrite(const std::string& name, const testing::BagEdit& edit) {
    const std::string out = dir_ / name;
    testing::RewriteBag(in_.bag, out, edit);
    return out;
  }
  void ExpectFaultThenResume(const std::string& faulty, const std::string& problem) {
    const std::string work = CopyOf(in_.bag_work);
    const Outputs before = e2e::DeterministicOutputs(work);
    ExpectCleanFailure(Run(faulty, work), work, before, problem);
    ExpectResumes(Run(in_.bag, work), work, in_.bag_work);
  }
};

TEST_F(TimingFaultTest, ScanStampGoesBackwards) {
  int64_t previous = 0;
  const std::string bag = Rewrite("backwards.bag", [&](const BagRecord& r, size_t i) {
    BagRecord w = r;
    if (r.kind == Kind::kCloud && i == 3) w.stamp_ns = previous - 50'000'000;
    if (r.kind == Kind::kCloud) previous = r.stamp_ns;
    return std::vector<BagRecord>{w};
  });
  ExpectFaultThenResume(bag, "backwards.bag: [^ ]+ message 4 .*: header stamp goes backwards by 0.05[0-9]* s");
}

TEST_F(TimingFaultTest, ImuSamplesOutOfOrder) {
  // Samples 100 and 101 swap places in the bag, as a recorder with two
  // threads can store them.
  BagRecord held;
  const std::string bag = Rewrite("swapped.bag", [&](const BagRecord& r, size_t i) -> std::vector<BagRecord> {
    if (r.kind != Kind::kImu || (i != 100 && i != 101)) return {r};
    if (i == 100) {
      held = r;
      return {};
    }
    BagRecord first = r, second = held;
    second.receive_ns = r.receive_ns + 1;
    return {first, second};
  });
  ExpectFaultThenResume(bag, "swapped.bag: [^ ]+ message 102 .*: header stamp goes backwards by 0.00[0-9]+ s");
}

TEST_F(TimingFaultTest, ScanStampedAnHourAhead) {
  const std::string bag = Rewrite("future.bag", [&](const BagRecord& r, size_t i) {
    BagRecord w = r;
    if (r.kind == Kind::kCloud && i == 3) w.stamp_ns += 3600'000'000'000;
    return std::vector<BagRecord>{w};
  });
  ExpectFaultThenResume(bag, "future.bag: [^ ]+ message [45] .*(3600|3599\\.[0-9]+) s");
}

TEST_F(TimingFaultTest, ImuGapLongerThanAllowed) {
  const std::string bag = Rewrite("gap.bag", [&](const BagRecord& r, size_t i) {
    if (r.kind == Kind::kImu && i >= 100 && i < 250) return std::vector<BagRecord>{};
    return std::vector<BagRecord>{r};
  });
  ExpectFaultThenResume(bag, "gap.bag: [^ ]+ message 101 .*: IMU gap of 0.75[0-9]* s exceeds input.max_imu_gap_s");
}

TEST_F(TimingFaultTest, ImuAtTenHertzIsRefused) {
  const std::string bag = Rewrite("slow_imu.bag", [&](const BagRecord& r, size_t i) {
    if (r.kind == Kind::kImu && i % 20 != 0) return std::vector<BagRecord>{};
    return std::vector<BagRecord>{r};
  });
  ExpectFaultThenResume(bag, "slow_imu.bag: [^ ]+: IMU at 10.0 Hz");
}

TEST_F(TimingFaultTest, LidarOnAnotherClock) {
  const std::string bag = Rewrite("clock.bag", [&](const BagRecord& r, size_t) {
    BagRecord w = r;
    if (r.kind == Kind::kCloud) w.stamp_ns -= 1000'000'000'000;  // 1000 s: time since boot, say
    return std::vector<BagRecord>{w};
  });
  ExpectFaultThenResume(bag, "clock.bag: no scan after the IMU initialisation .*the LiDAR and IMU clocks differ; "
                            "set input.lidar_time_offset_s");
}

// Duplicates are no fault of the survey's content: a recorder that stored
// every message twice gives the same outputs as one that did not.
TEST_F(TimingFaultTest, EveryMessageTwiceGivesTheSameOutputs) {
  const std::string bag = Rewrite("twice.bag", [&](const BagRecord& r, size_t) {
    BagRecord again = r;
    again.receive_ns += 1;
    return std::vector<BagRecord>{r, again};
  });
  const std::string work = dir_ / "work";
  const auto r = Run(bag, work);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Outputs expected = e2e::DeterministicOutputs(in_.bag_work);
  Outputs got = e2e::DeterministicOutputs(work);
  EXPECT_EQ(got, expected);
}

}  // namespace
}  // namespace forestinv::faults
