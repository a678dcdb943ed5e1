// ROS 1 bags damaged as copies and recorders damage them: cut short (a
// killed recorder, an interrupted copy), bits flipped (a bad card), empty,
// not a bag at all, an older bag format.
#include "faults/fault_fixture.hpp"
#include "support/bag_writer.hpp"

namespace forestinv::faults {
namespace {

class BagFaultTest : public FaultTest {
 protected:
  // Runs `faulty` in a copy of the finished work directory, checks the
  // failure contract, then resumes with the intact bag.
  void ExpectFaultThenResume(const std::string& faulty, const std::string& problem, const std::string& extra = "") {
    const std::string work = CopyOf(in_.bag_work);
    const Outputs before = e2e::DeterministicOutputs(work);
    ExpectCleanFailure(Run(faulty, work, extra), work, before, problem);
    ExpectResumes(Run(in_.bag, work), work, in_.bag_work);
  }
};

TEST_F(BagFaultTest, CutShortSaysHowFarItIsReadableAndHowToGoOn) {
  const std::string bag = dir_ / "cut.bag";
  testing::CopyTruncated(in_.bag, bag, fs::file_size(in_.bag) * 6 / 10);
  ExpectFaultThenResume(bag, "cut.bag: truncated bag: readable up to byte [0-9]+ of [0-9]+ .*--allow-truncated");
}

TEST_F(BagFaultTest, CutInsideTheFileHeaderIsNotABag) {
  const std::string bag = dir_ / "head.bag";
  testing::CopyTruncated(in_.bag, bag, 100);
  ExpectFaultThenResume(bag, "head.bag: ");
}

TEST_F(BagFaultTest, FlippedBitsInAChunkAreAnErrorNamingTheBag) {
  // A byte of every 4 KiB from the middle on: compressed chunk data, chunk
  // and record headers, the index.
  const std::string bag = Copy(in_.bag, "flipped.bag");
  std::string bytes = testing::ReadFile(bag);
  for (size_t at = bytes.size() / 2; at < bytes.size(); at += 4096) bytes[at] = char(bytes[at] ^ 0x5a);
  testing::WriteFile(bag, bytes);
  ExpectFaultThenResume(bag, "flipped.bag: ");
}

TEST_F(BagFaultTest, FlippedIndexPositionFallsBackToTheRecordsOrSaysWhy) {
  // The file header's index_pos points past the end: the bag looks unclosed.
  const std::string bag = Copy(in_.bag, "index.bag");
  std::string bytes = testing::ReadFile(bag);
  const size_t at = bytes.find("index_pos=");
  ASSERT_NE(at, std::string::npos);
  bytes[at + 10 + 7] = char(bytes[at + 10 + 7] ^ 0x40);  // the top byte of the uint64
  testing::WriteFile(bag, bytes);
  ExpectFaultThenResume(bag, "index.bag: truncated bag: readable up to byte");
}

TEST_F(BagFaultTest, EmptyFileIsNotABag) {
  const std::string bag = dir_ / "empty.bag";
  testing::WriteFile(bag, "");
  ExpectFaultThenResume(bag, "empty.bag: not a ROS1 bag \\(empty file");
}

TEST_F(BagFaultTest, TextFileIsNotABag) {
  const std::string bag = dir_ / "notes.bag";
  testing::WriteFile(bag, "field notes, plot 7\n");
  ExpectFaultThenResume(bag, "notes.bag: not a ROS1 bag \\(starts with \"field notes");
}

TEST_F(BagFaultTest, OlderBagFormatIsNamed) {
  const std::string bag = dir_ / "old.bag";
  testing::WriteFile(bag, "#ROSBAG V1.2\n" + std::string(4096, '\0'));
  ExpectFaultThenResume(bag, "old.bag: not a ROS1 bag v2.0 \\(found \"#ROSBAG V1.2\"");
}

}  // namespace
}  // namespace forestinv::faults
