// LAS maps (inventory-only runs) damaged: cut short, bits flipped in the
// header's counts and scales, an unknown point format, LAZ handed over as
// LAS, an empty file, another format under a .las name.
#include <cstring>

#include "faults/fault_fixture.hpp"
#include "support/bag_writer.hpp"

namespace forestinv::faults {
namespace {

class LasFaultTest : public FaultTest {
 protected:
  void SetUp() override {
    las_ = dir_ / "map.las";
    bytes_ = testing::ReadFile(in_.map_las);
  }
  template <class T>
  void Put(size_t at, T v) {
    std::memcpy(&bytes_[at], &v, sizeof v);
  }
  // Writes the damaged bytes, runs them in a copy of the finished map work
  // directory, checks the failure contract, then resumes with the intact map.
  void ExpectFaultThenResume(const std::string& problem) {
    testing::WriteFile(las_, bytes_);
    const std::string work = CopyOf(in_.map_work);
    const Outputs before = e2e::DeterministicOutputs(work);
    ExpectCleanFailure(Run(las_, work), work, before, problem);
    ExpectResumes(Run(in_.map_las, work), work, in_.map_work);
  }
  std::string las_, bytes_;
};

TEST_F(LasFaultTest, CutShortPointsSayTheyDoNotFit) {
  bytes_.resize(bytes_.size() * 2 / 3);
  ExpectFaultThenResume("map.las: bad LAS header: [0-9]+ points of [0-9]+ bytes .* do not fit .*truncated");
}

TEST_F(LasFaultTest, CutInsideTheHeaderIsNotALasFile) {
  bytes_.resize(200);
  ExpectFaultThenResume("map.las: not a LAS file \\(only 200 bytes\\)");
}

TEST_F(LasFaultTest, FlippedPointCountIsCaughtAgainstTheFileSize) {
  Put<uint64_t>(247, uint64_t(1) << 40);  // LAS 1.4 64-bit point count
  ExpectFaultThenResume("map.las: bad LAS header: 1099511627776 points");
}

TEST_F(LasFaultTest, FlippedScaleIsNotPositive) {
  Put<double>(131, -0.001);
  ExpectFaultThenResume("map.las: bad LAS header: scale .* of axis x is not a positive finite number");
}

TEST_F(LasFaultTest, UnknownPointFormat) {
  bytes_[104] = char(27);
  ExpectFaultThenResume("map.las: bad LAS header: unknown point data format 27");
}

TEST_F(LasFaultTest, LazCompressedPointsSayHowToDecompress) {
  bytes_[104] = char(uint8_t(bytes_[104]) | 0x80);
  ExpectFaultThenResume("map.las: LAZ-compressed points .*laszip");
}

TEST_F(LasFaultTest, FlippedPointOffsetLiesOutsideTheFile) {
  Put<uint32_t>(96, 0x7fffffff);
  ExpectFaultThenResume("map.las: bad LAS header: point data offset 2147483647 lies outside");
}

TEST_F(LasFaultTest, EmptyFile) {
  bytes_.clear();
  ExpectFaultThenResume("segment: .*map.las: named like a LAS file but its content is not a known point-cloud format");
}

TEST_F(LasFaultTest, PlyUnderALasName) {
  bytes_ = "ply\nformat ascii 1.0\nelement vertex 0\nend_header\n" + std::string(300, ' ');
  ExpectFaultThenResume("segment: .*map.las: named like a LAS file but its content is a PLY file");
}

}  // namespace
}  // namespace forestinv::faults
