// `toonface portrait`: a photo in, a rig file out that the other commands
// load; bad input is one line, exit 1 (2 for a bad --set), nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;
using toonface::testing::error_lines;
using toonface::testing::run;
using toonface::testing::shell_quote;
using toonface::testing::TempDir;

std::string exe() {
  return shell_quote(TOONFACE_EXE);
}

// A frontal face of AFW with its eyes open (its portrait: tests/portrait/).
constexpr const char* kFrontal = "landmarks/afw/1051618982_1.jpg";
// A face turned about 34 degrees.
constexpr const char* kTurned = "landmarks/afw/2030653815_1.jpg";

TEST(PortraitCommand, APhotoGivesARigThatRenderLoadsAndAReportOfEveryChoice) {
  TOONFACE_REQUIRE_DATA(photo, kFrontal);
  TempDir dir;
  const auto r =
      run(exe() + " portrait " + shell_quote(photo) + " --out " + (dir / "me.json") + " --report " +
              (dir / "me.report.json") + " --set glasses=round --set hair_colour=#3b2a20",
          dir.path(), "portrait");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(error_lines(r.err).empty()) << r.err;
  std::ifstream report_file(dir / "me.report.json");
  const auto report = nlohmann::json::parse(report_file);
  for (const char* organ : {"face", "eyes", "brows", "nose", "mouth"}) {
    EXPECT_EQ(report["organs"][organ]["chosen_by"], "landmarks") << organ;
    EXPECT_GE(report["organs"][organ]["distances"].size(), 6u) << organ;
  }
  EXPECT_EQ(report["organs"]["glasses"]["variant"], "round");
  EXPECT_EQ(report["organs"]["glasses"]["chosen_by"], "hand");
  EXPECT_EQ(report["palette"]["hair"], "#3b2a20");
  // A real photo's skin is sampled: warm, neither grey nor the default.
  const auto& skin = report["sampled_colours"]["skin"]["lab"];
  EXPECT_GT(skin[1].get<double>(), 5) << skin.dump();
  EXPECT_GT(skin[2].get<double>(), 5) << skin.dump();
  const auto render = run(exe() + " render --rig " + (dir / "me.json") +
                              " -p yaw=25 -p mouth_open=1 -p eye_open=0 --out " + (dir / "me.png"),
                          dir.path(), "render");
  ASSERT_EQ(render.exit_code, 0) << render.err;
  const cv::Mat drawn = cv::imread(dir / "me.png");
  ASSERT_FALSE(drawn.empty());
  // The sampled skin colour is what the face is drawn in.
  const std::string hex = report["palette"]["skin"];
  const cv::Vec3b want(std::stoi(hex.substr(5, 2), nullptr, 16),
                       std::stoi(hex.substr(3, 2), nullptr, 16),
                       std::stoi(hex.substr(1, 2), nullptr, 16));
  int near = 0;
  for (int y = 0; y < drawn.rows; ++y)
    for (int x = 0; x < drawn.cols; ++x)
      near += cv::norm(drawn.at<cv::Vec3b>(y, x), want, cv::NORM_L1) < 12;
  EXPECT_GT(near, drawn.rows * drawn.cols / 20) << "the face is not drawn in " << hex;
}

TEST(PortraitCommand, NoFaceATurnedFaceOrABadSetIsOneLineAndNothingIsWritten) {
  TOONFACE_REQUIRE_DATA(turned, kTurned);
  TOONFACE_REQUIRE_DATA(frontal, kFrontal);
  TempDir dir;
  const std::string blank = dir / "blank.png";
  cv::imwrite(blank, cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 120, 150)));
  struct Case {
    std::string args;
    int code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {shell_quote(blank), 1, blank + ": no face found"},
      {shell_quote(turned), 1, turned + ": the face is turned too far"},
      {shell_quote(dir / "missing.jpg"), 1, dir / "missing.jpg"},
      {shell_quote(frontal) + " --set hair=mohawk", 2,
       "--set hair = 'mohawk': no such variant (auto, bob_fringe"},
      {shell_quote(frontal) + " --set ears=big", 2, "--set 'ears' is not an organ class"},
      {shell_quote(frontal) + " --set skin_colour=pink", 2,
       "--set skin = 'pink': expected a colour as #rrggbb"},
  };
  for (const Case& c : cases) {
    const auto r = run(exe() + " portrait " + c.args + " --out " + (dir / "p.json") + " --sheet " +
                           (dir / "p.png"),
                       dir.path(), "bad");
    EXPECT_EQ(r.exit_code, c.code) << c.args << ": " << r.err;
    const auto lines = error_lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << c.args << ": " << r.err;
    EXPECT_NE(lines[0].find(c.message), std::string::npos) << lines[0];
    EXPECT_FALSE(fs::exists(dir / "p.json")) << c.args;
    EXPECT_FALSE(fs::exists(dir / "p.png")) << c.args;
  }
}

TEST(PortraitCommand, OfSeveralFacesTheLargestIsUsedAndSaidSo) {
  TOONFACE_REQUIRE_DATA(frontal, kFrontal);
  TempDir dir;
  // The frontal photo beside a half-size copy of itself.
  const cv::Mat big = cv::imread(frontal);
  ASSERT_FALSE(big.empty());
  cv::Mat small;
  cv::resize(big, small, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  cv::Mat both(big.rows, big.cols + small.cols, CV_8UC3, cv::Scalar(200, 200, 200));
  big.copyTo(both(cv::Rect(0, 0, big.cols, big.rows)));
  small.copyTo(both(cv::Rect(big.cols, (big.rows - small.rows) / 2, small.cols, small.rows)));
  const std::string two = dir / "two.png";
  cv::imwrite(two, both);
  const auto r = run(exe() + " portrait " + shell_quote(two) + " --out " + (dir / "p.json") +
                         " --report " + (dir / "r.json"),
                     dir.path(), "two");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("2 faces; the largest is used"), std::string::npos) << r.err;
  // The face used is the large one, on the left.
  std::ifstream f(dir / "r.json");
  const auto report = nlohmann::json::parse(f);
  const auto& box = report["face_landmarks_box_px"];
  EXPECT_LT(box[0].get<int>() + box[2].get<int>(), big.cols) << box.dump();
  EXPECT_GT(box[2].get<int>(), big.cols / 4) << box.dump();
}

}  // namespace
}  // namespace toonface::daemon
