// ROS 2 bag folders (MCAP) damaged: the .mcap cut short, bits flipped in a
// chunk (its CRC-32 catches it), not MCAP at all, empty, a directory in the
// place of the .mcap, metadata.yaml naming a file that is not there.
#include <cstring>

#include "faults/fault_fixture.hpp"
#include "support/bag_writer.hpp"

namespace forestinv::faults {
namespace {

class McapFaultTest : public FaultTest {
 protected:
  void SetUp() override {
    folder_ = Copy(in_.mcap, "ros2bag");
    for (const auto& e : fs::directory_iterator(folder_)) {
      if (e.path().extension() == ".mcap") mcap_ = e.path().string();
    }
    ASSERT_FALSE(mcap_.empty()) << "no .mcap in " << in_.mcap;
  }
  // Runs the damaged folder in a copy of the finished work directory (which
  // ran the ROS 1 bag of the same survey), checks the failure contract, then
  // resumes with the intact ROS 1 bag.
  void ExpectFaultThenResume(const std::string& problem) {
    const std::string work = CopyOf(in_.bag_work);
    const Outputs before = e2e::DeterministicOutputs(work);
    ExpectCleanFailure(Run(folder_, work), work, before, problem);
    ExpectResumes(Run(in_.bag, work), work, in_.bag_work);
  }
  std::string folder_, mcap_;
};

TEST_F(McapFaultTest, CutShortSaysHowFarItIsReadableAndHowToGoOn) {
  testing::TruncateFile(mcap_, fs::file_size(mcap_) / 2);
  ExpectFaultThenResume("\\.mcap.*(truncated|cut short).*--allow-truncated");
}

// Where the compressed records of the first Chunk record start: records are
// opcode (1), length (8), content; a chunk's content is start and end time,
// uncompressed size (8 each), CRC (4), compression (string), compressed size (8).
size_t FirstChunkRecords(const std::string& b) {
  auto u64 = [&](size_t at) {
    uint64_t v;
    std::memcpy(&v, &b[at], 8);
    return v;
  };
  for (size_t pos = 8; pos + 9 <= b.size(); pos += 9 + u64(pos + 1)) {
    if (b[pos] != 0x06) continue;
    uint32_t name_len;
    std::memcpy(&name_len, &b[pos + 9 + 28], 4);
    return pos + 9 + 28 + 4 + name_len + 8;
  }
  return std::string::npos;
}

TEST_F(McapFaultTest, FlippedBitInAChunkFailsItsCrc) {
  std::string bytes = testing::ReadFile(mcap_);
  const size_t records = FirstChunkRecords(bytes);
  ASSERT_LT(records + 64, bytes.size()) << "no chunk found";
  bytes[records + 48] = char(bytes[records + 48] ^ 0x10);
  testing::WriteFile(mcap_, bytes);
  ExpectFaultThenResume("\\.mcap: chunk at byte [0-9]+: (CRC mismatch|zstd)");
}

TEST_F(McapFaultTest, NotMcapIsNamed) {
  testing::WriteFile(mcap_, "PK\x03\x04 a zip file, not a bag");
  ExpectFaultThenResume("\\.mcap: not an MCAP file \\(starts with \"PK");
}

TEST_F(McapFaultTest, EmptyMcapIsNamed) {
  testing::WriteFile(mcap_, "");
  ExpectFaultThenResume("\\.mcap: empty file");
}

TEST_F(McapFaultTest, DirectoryWhereTheMcapShouldBe) {
  fs::remove(mcap_);
  fs::create_directory(mcap_);
  ExpectFaultThenResume("metadata.yaml: lists [a-z_0-9]+\\.mcap, which is a directory, not a file");
}

TEST_F(McapFaultTest, MetadataNamesAMissingFile) {
  fs::remove(mcap_);
  ExpectFaultThenResume("\\.mcap.*(no such file|missing|not found)");
}

}  // namespace
}  // namespace forestinv::faults
