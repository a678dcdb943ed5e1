// Messages inside an intact bag that contradict themselves or the survey: a
// PointCloud2 whose row_step, point_step or data size disagrees with its
// layout, a field of an unknown datatype, a cloud without x/y/z, a scan of
// NaN points only. Made by rewriting the simulated survey (RewriteBag) with
// the fault in its third scan.
#include "faults/fault_fixture.hpp"
#include "support/bag_rewrite.hpp"

namespace forestinv::faults {
namespace {

using testing::BagRecord;

constexpr size_t kFaultyScan = 2;

class MessageFaultTest : public FaultTest {
 protected:
  // The survey with `edit` applied to its third scan.
  std::string WithScanEdit(const std::string& name, const std::function<void(BagRecord*)>& edit) {
    const std::string out = dir_ / name;
    testing::RewriteBag(in_.bag, out, [&](const BagRecord& r, size_t index) {
      BagRecord w = r;
      if (r.kind == BagRecord::Kind::kCloud && index == kFaultyScan) edit(&w);
      return std::vector<BagRecord>{w};
    });
    return out;
  }
  void ExpectFaultThenResume(const std::string& faulty, const std::string& problem, const std::string& extra = "") {
    const std::string work = CopyOf(in_.bag_work);
    const Outputs before = e2e::DeterministicOutputs(work);
    ExpectCleanFailure(Run(faulty, work, extra), work, before, problem);
    ExpectResumes(Run(in_.bag, work), work, in_.bag_work);
  }
  // "<bag>: /points message 3 at ... s into the bag (header stamp ...): "
  static std::string Where(const std::string& name) {
    return name + ": /[a-z_/]+ message 3 at [0-9.]+ s into the bag \\(header stamp [0-9.]+ s\\): ";
  }
};

TEST_F(MessageFaultTest, RowStepShorterThanItsPoints) {
  const std::string bag = WithScanEdit("row_step.bag", [](BagRecord* r) { r->row_step = r->row_step / 2; });
  ExpectFaultThenResume(bag, Where("row_step.bag") + "PointCloud2 row_step [0-9]+");
}

TEST_F(MessageFaultTest, PointStepShorterThanItsFields) {
  const std::string bag = WithScanEdit("point_step.bag", [](BagRecord* r) { r->point_step = 8; });
  ExpectFaultThenResume(bag, Where("point_step.bag") + "PointCloud2 field '[a-z_]+' \\(offset [0-9]+");
}

TEST_F(MessageFaultTest, DataShorterThanItsLayout) {
  const std::string bag = WithScanEdit("data.bag", [](BagRecord* r) { r->data.resize(r->data.size() / 3); });
  ExpectFaultThenResume(bag, Where("data.bag") + "PointCloud2 (data has [0-9]+ bytes but|row_step)");
}

TEST_F(MessageFaultTest, ZeroPointStep) {
  const std::string bag = WithScanEdit("zero_step.bag", [](BagRecord* r) { r->point_step = 0; });
  ExpectFaultThenResume(bag, Where("zero_step.bag") + "PointCloud2 has point_step 0");
}

TEST_F(MessageFaultTest, UnknownDatatypeOfACoordinate) {
  const std::string bag = WithScanEdit("datatype.bag", [](BagRecord* r) {
    for (auto& f : r->fields) {
      if (f.name == "x") f.datatype = 13;
    }
  });
  ExpectFaultThenResume(bag, Where("datatype.bag") + "PointCloud2 field 'x' has unknown datatype 13");
}

TEST_F(MessageFaultTest, NoCoordinates) {
  const std::string bag = WithScanEdit("no_xyz.bag", [](BagRecord* r) {
    for (auto& f : r->fields) f.name = "u_" + f.name;
  });
  ExpectFaultThenResume(bag, Where("no_xyz.bag") + "PointCloud2 has no x/y/z fields \\(fields: u_x");
}

TEST_F(MessageFaultTest, AllNanScanSaysHowToSkipIt) {
  const std::string bag = WithScanEdit("nan.bag", [](BagRecord* r) {
    for (const auto& f : r->fields) {
      if (f.name != "x" && f.name != "y" && f.name != "z") continue;
      ASSERT_EQ(f.datatype, io::kPfFloat32);
      const float nan = std::numeric_limits<float>::quiet_NaN();
      for (size_t p = 0; p + r->point_step <= r->data.size(); p += r->point_step) {
        std::memcpy(&r->data[p + f.offset], &nan, sizeof nan);
      }
    }
  });
  ExpectFaultThenResume(bag, Where("nan.bag") + "scan has no valid points .*set input.skip_empty_scans");
  // As the message says: the same bag runs with the scan skipped.
  const auto r = Run(bag, dir_ / "skip", "--set input.skip_empty_scans=true");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace
}  // namespace forestinv::faults
