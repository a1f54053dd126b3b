// Tests of data_loaders/data_check (`rrr data-check`): a clean fixture tree passes, and planted
// faults -- a missing frame file, a unit error, a pose/image count mismatch -- are reported by
// name.
#include "data_loaders/data_check.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "data_loaders/readers/reader_util.h"
#include "rrr/core/file_util.h"
#include "rrr/io/text_format.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

// A 7-Scenes tree: scene "chess", test sequences seq-01 and seq-02, 4 frames each at 640x480 (the size
// its fixed intrinsics describe), depth in mm.
// `depth_value(seq, frame)` is the stored uint16 value.
void WriteSevenScenes(const std::string& root, const std::function<uint16_t(int, int)>& depth_value) {
  WriteFileAtomic((CreateDirectories(root + "/chess"), root + "/chess/TestSplit.txt"), "sequence1\nsequence2\n");
  for (int s = 1; s <= 2; ++s) {
    for (int i = 0; i < 4; ++i) {
      const std::string stem = root + "/chess/seq-" + ZeroPad(s, 2) + "/frame-" + ZeroPad(i, 6);
      WriteRgbImage(stem + ".color.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(50, 60, 70)));
      WriteSingleChannelImage(stem + ".depth.proj.png", cv::Mat(480, 640, CV_16UC1, cv::Scalar(depth_value(s, i))));
      WriteFileAtomic(stem + ".pose.txt", "1 0 0 " + FormatDouble(0.1 * i) + "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    }
  }
}

DataCheckReport Check(const std::string& root, const std::string& name = "7scenes") {
  DatasetOptions d;
  d.name = name;
  d.root = root;
  return CheckDataset(d, DataCheckOptions());
}

bool Mentions(const SequenceCheck& s, const std::string& text) {
  for (const std::string& p : s.problems)
    if (p.find(text) != std::string::npos) return true;
  return false;
}

TEST(DataCheck, CleanTreePasses) {
  testing::TempDir root;
  WriteSevenScenes(root.path().string(), [](int, int) { return 1500; });
  const DataCheckReport r = Check(root.path().string());
  ASSERT_EQ(r.sequences.size(), 2u);
  EXPECT_EQ(r.ProblemCount(), 0u) << r.Summary();
  EXPECT_EQ(r.sequences[0].checked, 4u);
  EXPECT_NEAR(r.sequences[0].median_depth, 1.5, 1e-6);
  EXPECT_NEAR(r.sequences[0].valid_fraction, 1.0, 1e-9);
}

TEST(DataCheck, ReportsPlantedMissingFrame) {
  testing::TempDir root;
  WriteSevenScenes(root.path().string(), [](int, int) { return 1500; });
  const std::string missing = root.Sub("chess/seq-02/frame-000002.depth.proj.png");
  std::filesystem::remove(missing);
  const DataCheckReport r = Check(root.path().string());
  EXPECT_TRUE(r.sequences[0].ok()) << r.Summary();
  const SequenceCheck& bad = r.sequences[1];
  EXPECT_EQ(bad.name, "chess/seq-02");
  EXPECT_EQ(bad.missing_files, 1u);
  EXPECT_EQ(bad.unreadable, 1u);
  EXPECT_EQ(bad.checked, 3u);
  EXPECT_TRUE(Mentions(bad, missing)) << r.Summary();
  EXPECT_NE(r.Summary().find("frame-000002"), std::string::npos);
}

TEST(DataCheck, ReportsPlantedUnitErrors) {
  // Sequence 2 was exported in metres instead of millimetres (1.5 m stored as 2): every depth is
  // 2 mm. Sequence 1 has one frame exported in 1/10 mm (15000 = 15 m read as mm).
  testing::TempDir root;
  WriteSevenScenes(root.path().string(), [](int s, int i) -> uint16_t { return s == 2 ? 2 : (i == 3 ? 9000 : 900); });
  const DataCheckReport r = Check(root.path().string());
  ASSERT_EQ(r.sequences.size(), 2u);
  EXPECT_TRUE(Mentions(r.sequences[1], "median depth 0.002 m is outside the plausible")) << r.Summary();
  EXPECT_TRUE(Mentions(r.sequences[0], "frame-000003: median depth 9")) << r.Summary();
  EXPECT_EQ(r.sequences[0].problems.size(), 1u) << r.Summary();  // the other frames are fine
}

TEST(DataCheck, ReportsCountMismatchAndImplausibleIntrinsics) {
  testing::TempDir root;
  const std::string dir = root.Sub("room");
  for (int i = 0; i < 2; ++i) {
    WriteRgbImage(dir + "/images/img" + std::to_string(i) + ".png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
    WriteSingleChannelImage(dir + "/depth/depth" + std::to_string(i) + ".png",
                            cv::Mat(48, 64, CV_16UC1, cv::Scalar(2000)));
  }
  WriteFileAtomic(dir + "/poses.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");  // one pose for two images
  const DataCheckReport r = Check(root.path().string(), "nrgbd");
  ASSERT_EQ(r.sequences.size(), 1u);
  EXPECT_TRUE(Mentions(r.sequences[0], "has 1 poses but images/ has 2 images")) << r.Summary();
  // NRGBD's fixed intrinsics (f = 554, c = 320, 240) do not fit a 64x48 image.
  WriteFileAtomic(dir + "/poses.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  const DataCheckReport k = Check(root.path().string(), "nrgbd");
  EXPECT_TRUE(Mentions(k.sequences[0], "principal point")) << k.Summary();
}

}  // namespace
}  // namespace rrr
