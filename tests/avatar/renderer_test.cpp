// Renders the shipped rigs with OSMesa (headless) and checks what a viewer
// would see: mirror symmetry, blinking, the mouth opening, roll, sizes.
#include "avatar/renderer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "avatar/scene.hpp"
#include "avatar/sheet.hpp"
#include "tests/avatar/avatar_support.hpp"

namespace toonface::avatar {
namespace {

using namespace toonface::avatar::testing;

cv::Point2d centroid(const cv::Mat& mask) {
  const cv::Moments m = cv::moments(mask, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

class EachRig : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Shipped, EachRig, ::testing::Values("kid", "cat"));

TEST(AvatarRenderer, UsesLlvmpipe) {
  auto renderer = make_renderer(shipped_rig("kid"), 64, 48);
  ASSERT_TRUE(renderer);
  EXPECT_NE(renderer->gl_renderer().find("llvmpipe"), std::string::npos) << renderer->gl_renderer();
}

TEST(AvatarRenderer, RejectsBadSettingsAndMissingRigs) {
  RenderSettings settings;
  settings.width_px = 8;
  auto small = Renderer::create(settings);
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.error().message.find("8x480"), std::string::npos) << small.error().message;
  settings.width_px = 640;
  settings.background_rgba = {0, 0, 300, 255};
  EXPECT_FALSE(Renderer::create(settings).ok());
  settings.background_rgba = {0, 0, 0, 255};
  settings.rig_path = "/nonexistent/rig.json";
  auto missing = Renderer::create(settings);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/rig.json"), std::string::npos);
}

TEST_P(EachRig, BackgroundIsTheConfiguredColourAndTheCharacterCoversTheMiddle) {
  auto renderer = make_renderer(shipped_rig(GetParam()), 160, 120, {10, 20, 200, 255});
  ASSERT_TRUE(renderer);
  const cv::Mat img = render_mat(*renderer, {});
  for (cv::Point corner : {cv::Point(0, 0), cv::Point(159, 0), cv::Point(0, 50)}) {
    EXPECT_EQ(img.at<cv::Vec4b>(corner), cv::Vec4b(10, 20, 200, 255)) << corner;
  }
  EXPECT_NE(img.at<cv::Vec4b>(60, 80), cv::Vec4b(10, 20, 200, 255));
}

TEST(AvatarRenderer, TransparentBackgroundKeepsStraightAlpha) {
  auto renderer = make_renderer(shipped_rig("kid"), 320, 240, {0, 0, 0, 0});
  ASSERT_TRUE(renderer);
  const cv::Mat img = render_mat(*renderer, {});
  EXPECT_EQ(img.at<cv::Vec4b>(0, 0)[3], 0);
  // Partly covered pixels at the outer edge carry the stroke's colour, not a
  // darkened (premultiplied) one... and there are such pixels (antialiasing).
  int partial = 0, dark = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec4b p = img.at<cv::Vec4b>(y, x);
      if (p[3] > 20 && p[3] < 200) {
        ++partial;
        if (p[0] + p[1] + p[2] < 60) ++dark;
      }
    }
  }
  EXPECT_GT(partial, 100);
  EXPECT_LT(dark, partial / 10) << "edges look premultiplied";
}

TEST_P(EachRig, YawMirrorsAcrossTheVerticalAxis) {
  auto renderer = make_renderer(shipped_rig(GetParam()), 320, 240);
  ASSERT_TRUE(renderer);
  for (double t : {15.0, 30.0}) {
    RigParams left, right;
    left.yaw_deg = t;
    right.yaw_deg = -t;
    left.gaze_x = 0.5;
    right.gaze_x = -0.5;
    const cv::Mat a = render_mat(*renderer, left);
    const cv::Mat b = render_mat(*renderer, right);
    cv::Mat b_flipped;
    cv::flip(b, b_flipped, 1);
    const double mirrored = mean_abs_diff(a, b_flipped);
    const double direct = mean_abs_diff(a, b);
    std::printf("%s yaw +-%.0f: mean abs diff direct %.2f, mirrored %.2f\n", GetParam().c_str(), t,
                direct, mirrored);
    EXPECT_GT(direct, 5.0);
    EXPECT_LT(mirrored, 1.0);
    EXPECT_LT(mirrored * 10, direct);
  }
}

TEST_P(EachRig, PositiveYawMovesTheFaceTowardTheImageLeft) {
  const Rig rig = with_marker(shipped_rig(GetParam()), {"mouth"}, kMarker);
  auto renderer = make_renderer(rig, 320, 240);
  ASSERT_TRUE(renderer);
  RigParams params;
  params.mouth_open = 1;
  const double x_rest = centroid(mask_of(render_mat(*renderer, params), kMarker)).x;
  params.yaw_deg = 25;
  const double x_turned = centroid(mask_of(render_mat(*renderer, params), kMarker)).x;
  EXPECT_LT(x_turned, x_rest - 10);
}

TEST_P(EachRig, TheFarEarGoesBehindTheHeadWhenTurned) {
  SceneBuilder scene(shipped_rig(GetParam()), 320, 240, true);
  const std::string behind = GetParam() == "kid" ? "hair_back" : "face";
  auto index_of = [](const std::vector<std::string>& order, const std::string& name) {
    return std::find(order.begin(), order.end(), name) - order.begin();
  };
  RigParams params;
  params.yaw_deg = 40;  // turned to the image's left: the left ear is far
  auto turned = scene.draw_order(params);
  EXPECT_LT(index_of(turned, "ear_left"), index_of(turned, behind));
  EXPECT_LT(index_of(turned, "ear_left"), index_of(turned, "ear_right"));
  params.yaw_deg = -40;
  auto other = scene.draw_order(params);
  EXPECT_LT(index_of(other, "ear_right"), index_of(other, behind));
}

TEST_P(EachRig, ClosedEyesHideAtLeast80PercentOfTheEyeWhites) {
  const Rig rig =
      with_marker(shipped_rig(GetParam()), {"eye_white_left", "eye_white_right"}, kMarker);
  auto renderer = make_renderer(rig, 640, 480);
  ASSERT_TRUE(renderer);
  RigParams params;
  const int open = count_of(render_mat(*renderer, params), kMarker);
  params.eye_open_left = params.eye_open_right = 0;
  const int closed = count_of(render_mat(*renderer, params), kMarker);
  params.eye_open_left = 0;
  params.eye_open_right = 1;
  const int wink = count_of(render_mat(*renderer, params), kMarker);
  std::printf("%s eye-white pixels: open %d, closed %d, one closed %d\n", GetParam().c_str(), open,
              closed, wink);
  EXPECT_GT(open, 500);
  EXPECT_LE(closed, open / 5);
  EXPECT_NEAR(wink, (open + closed) / 2.0, 0.1 * open);
}

TEST_P(EachRig, MouthInteriorGrowsMonotonically) {
  const Rig rig = with_marker(shipped_rig(GetParam()), {"mouth"}, kMarker);
  const int teeth = rig.part_index(GetParam() == "kid" ? "teeth" : "fangs");
  const int tongue = rig.part_index("tongue");
  ASSERT_GE(teeth, 0);
  ASSERT_GE(tongue, 0);
  // Teeth and tongue are inside the mouth too: mark them as well.
  const Rig marked = with_marker(rig, {rig.parts[teeth].name, "tongue"}, kMarker);
  auto renderer = make_renderer(marked, 640, 480);
  ASSERT_TRUE(renderer);
  int previous = -1;
  std::vector<int> areas;
  for (int k = 0; k <= 10; ++k) {
    RigParams params;
    params.mouth_open = k / 10.0;
    const int area = count_of(render_mat(*renderer, params), kMarker);
    areas.push_back(area);
    EXPECT_GE(area, previous) << "mouth_open " << k / 10.0;
    previous = area;
  }
  std::printf("%s mouth interior px at open 0, 0.5, 1: %d %d %d\n", GetParam().c_str(), areas[0],
              areas[5], areas[10]);
  EXPECT_LT(areas[0], 40);
  EXPECT_GT(areas[10], 400);
  EXPECT_GT(areas[10], areas[5] * 1.3);
}

TEST_P(EachRig, TeethAndTongueStayInsideTheMouth) {
  const std::string teeth_name = GetParam() == "kid" ? "teeth" : "fangs";
  const Rig base = shipped_rig(GetParam());
  auto without = make_renderer(with_marker(base, {"mouth"}, kMarker), 320, 240);
  Rig hidden = with_marker(base, {"mouth"}, kMarker);
  for (const std::string& name : {teeth_name, std::string("tongue")})
    hidden.parts[hidden.part_index(name)].opacity = {-1, {0}, {0}};
  auto mouth_only = make_renderer(hidden, 320, 240);
  ASSERT_TRUE(without && mouth_only);
  RigParams params;
  params.mouth_open = 0.8;
  // Everything that differs between with and without teeth lies where the
  // mouth interior is.
  const cv::Mat a = render_mat(*without, params), b = render_mat(*mouth_only, params);
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  cv::cvtColor(diff, diff, cv::COLOR_RGBA2GRAY);
  cv::Mat interior = mask_of(b, kMarker, 60);
  cv::dilate(interior, interior, cv::Mat(), cv::Point(-1, -1), 1);
  const cv::Mat changed = diff > 10;
  cv::Mat outside;
  cv::bitwise_and(changed, ~interior, outside);
  EXPECT_GT(cv::countNonZero(changed), 50);
  EXPECT_LT(cv::countNonZero(outside), 3);
}

// The head outline as a mask (face part in the marker colour), rotated back
// by candidate angles about the neck pivot: the best match is the roll.
TEST_P(EachRig, RollTurnsTheHeadOutlineByTheAskedAngle) {
  const Rig rig = with_marker(shipped_rig(GetParam()), {"face"}, kMarker);
  const Vec2 pivot = rig.neck_pivot;
  auto renderer = make_renderer(rig, 320, 240);
  ASSERT_TRUE(renderer);
  const FrameLayout layout = layout_for(320, 240);
  const cv::Point2f pivot_px(static_cast<float>(layout.centre_x_px + pivot.x * layout.px_per_unit),
                             static_cast<float>(layout.centre_y_px - pivot.y * layout.px_per_unit));
  cv::Mat rest = mask_of(render_mat(*renderer, {}), kMarker, 40);
  for (double roll : {-25.0, 12.0, 30.0}) {
    RigParams params;
    params.roll_deg = roll;
    const cv::Mat rolled = mask_of(render_mat(*renderer, params), kMarker, 40);
    double best_angle = 0, best_iou = -1;
    for (double a = roll - 4; a <= roll + 4; a += 0.25) {
      // Positive roll is clockwise in the image; OpenCV's angle is
      // counter-clockwise.
      const cv::Mat m = cv::getRotationMatrix2D(pivot_px, -a, 1.0);
      cv::Mat turned;
      cv::warpAffine(rest, turned, m, rest.size(), cv::INTER_NEAREST);
      const double inter = cv::countNonZero(turned & rolled);
      const double uni = cv::countNonZero(turned | rolled);
      if (inter / uni > best_iou) {
        best_iou = inter / uni;
        best_angle = a;
      }
    }
    std::printf("%s roll %.0f: best match %.2f deg (IoU %.3f)\n", GetParam().c_str(), roll,
                best_angle, best_iou);
    EXPECT_NEAR(best_angle, roll, 1.0);
    EXPECT_GT(best_iou, 0.9);
  }
}

TEST_P(EachRig, BrowsRise) {
  const Rig rig = with_marker(shipped_rig(GetParam()), {"brow_left"}, kMarker);
  auto renderer = make_renderer(rig, 320, 240);
  ASSERT_TRUE(renderer);
  RigParams params;
  const double y_rest = centroid(mask_of(render_mat(*renderer, params), kMarker)).y;
  params.brow_left = 1;
  const double y_raised = centroid(mask_of(render_mat(*renderer, params), kMarker)).y;
  EXPECT_LT(y_raised, y_rest - 3);
}

TEST_P(EachRig, GazeMovesThePupils) {
  const Rig rig = with_marker(shipped_rig(GetParam()), {"pupil_left", "pupil_right"}, kMarker);
  auto renderer = make_renderer(rig, 320, 240);
  ASSERT_TRUE(renderer);
  RigParams params;
  const cv::Point2d rest = centroid(mask_of(render_mat(*renderer, params), kMarker));
  params.gaze_x = 1;
  params.gaze_y = 1;
  const cv::Point2d moved = centroid(mask_of(render_mat(*renderer, params), kMarker));
  EXPECT_GT(moved.x, rest.x + 2);
  EXPECT_LT(moved.y, rest.y - 1);
}

TEST_P(EachRig, RendersAtSmallAndLargeSizes) {
  const Rig rig = with_marker(shipped_rig(GetParam()), {"face"}, kMarker);
  for (auto [w, h] : {std::pair{16, 16}, std::pair{1920, 1080}, std::pair{640, 480}}) {
    auto renderer = make_renderer(rig, w, h);
    ASSERT_TRUE(renderer);
    const ImageView view = renderer->render({});
    EXPECT_EQ(view.width_px, w);
    EXPECT_EQ(view.height_px, h);
    EXPECT_EQ(view.stride_bytes, w * 4);
    const cv::Mat img(h, w, CV_8UC4, const_cast<std::uint8_t*>(view.data));
    const double share = count_of(img, kMarker) / static_cast<double>(w * h);
    if (w > 16) {
      EXPECT_GT(share, 0.06) << w << "x" << h;
      EXPECT_LT(share, 0.4) << w << "x" << h;
    }
  }
}

TEST(AvatarRenderer, TwoRenderersInOneThreadStaySeparate) {
  auto a = make_renderer(shipped_rig("kid"), 64, 64, {255, 0, 0, 255});
  auto b = make_renderer(shipped_rig("cat"), 96, 48, {0, 0, 255, 255});
  ASSERT_TRUE(a && b);
  const cv::Mat img_a = render_mat(*a, {});
  const cv::Mat img_b = render_mat(*b, {});
  const cv::Mat img_a2 = render_mat(*a, {});
  EXPECT_EQ(img_a.at<cv::Vec4b>(0, 0), cv::Vec4b(255, 0, 0, 255));
  EXPECT_EQ(img_b.at<cv::Vec4b>(0, 0), cv::Vec4b(0, 0, 255, 255));
  EXPECT_EQ(mean_abs_diff(img_a, img_a2), 0.0);
}

// The portrait replaces the generic rig in a running renderer: a fade of a
// few frames from the old picture to the new one, then the new rig alone.
TEST(AvatarRenderer, AReplacedRigFadesInOverTheAskedFramesThenIsDrawnAlone) {
  auto renderer = make_renderer(shipped_rig("kid"), 160, 120);
  auto cat = make_renderer(shipped_rig("cat"), 160, 120);
  ASSERT_TRUE(renderer && cat);
  const cv::Mat kid_img = render_mat(*renderer, {});
  const cv::Mat cat_img = render_mat(*cat, {});
  ASSERT_GT(mean_abs_diff(kid_img, cat_img), 10.0);
  constexpr int kFade = 4;
  renderer->replace_rig(shipped_rig("cat"), kFade);
  double previous_to_cat = mean_abs_diff(kid_img, cat_img);
  for (int i = 0; i < kFade; ++i) {
    const cv::Mat frame = render_mat(*renderer, {});
    const double to_cat = mean_abs_diff(frame, cat_img);
    const double to_kid = mean_abs_diff(frame, kid_img);
    EXPECT_LT(to_cat, previous_to_cat) << "fade frame " << i << " is not nearer the new rig";
    EXPECT_GT(to_kid, 0.5) << "fade frame " << i << " is still the old rig";
    EXPECT_GT(to_cat, 0.5) << "fade frame " << i << " is already the new rig";
    previous_to_cat = to_cat;
  }
  EXPECT_EQ(mean_abs_diff(render_mat(*renderer, {}), cat_img), 0.0);
  // Without a fade, the next frame is the new rig.
  renderer->replace_rig(shipped_rig("kid"), 0);
  EXPECT_EQ(mean_abs_diff(render_mat(*renderer, {}), kid_img), 0.0);
}

TEST_P(EachRig, AntialiasingSoftensEdges) {
  auto smooth = make_renderer(shipped_rig(GetParam()), 320, 240, {48, 160, 96, 255}, true);
  auto hard = make_renderer(shipped_rig(GetParam()), 320, 240, {48, 160, 96, 255}, false);
  ASSERT_TRUE(smooth && hard);
  auto colours = [](const cv::Mat& img) {
    std::vector<std::uint32_t> v;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec4b p = img.at<cv::Vec4b>(y, x);
        v.push_back(p[0] << 16 | p[1] << 8 | p[2]);
      }
    std::sort(v.begin(), v.end());
    return std::unique(v.begin(), v.end()) - v.begin();
  };
  const auto n_smooth = colours(render_mat(*smooth, {}));
  const auto n_hard = colours(render_mat(*hard, {}));
  std::printf("%s distinct colours: AA %ld, no AA %ld\n", GetParam().c_str(),
              static_cast<long>(n_smooth), static_cast<long>(n_hard));
  EXPECT_GT(n_smooth, 3 * n_hard);
}

// The contact sheet's cells all differ (no parameter is a no-op). Also
// leaves the sheet for a person to look at in $TOONFACE_AVATAR_SHEET_DIR.
TEST_P(EachRig, ContactSheetCellsDiffer) {
  RenderSettings settings;
  settings.width_px = 160;
  settings.height_px = 120;
  settings.rig_path = std::string(TOONFACE_SOURCE_DIR) + "/models/rigs/" + GetParam() + ".json";
  auto sheet = render_sheet(settings);
  ASSERT_TRUE(sheet.ok()) << sheet.error().message;
  const cv::Mat img(sheet->height_px, sheet->width_px, CV_8UC4, sheet->rgba.data());
  if (const char* dir = std::getenv("TOONFACE_AVATAR_SHEET_DIR"))
    write_png(std::string(dir) + "/" + GetParam() + "_sheet.png", img);
  const auto cells = sheet_cells();
  std::vector<cv::Mat> tiles;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    tiles.push_back(img(cv::Rect(static_cast<int>(k % kSheetColumns) * 160,
                                 static_cast<int>(k / kSheetColumns) * 120, 160, 120)));
  }
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    for (std::size_t j = i + 1; j < tiles.size(); ++j) {
      if (cells[i].label == "neutral" && cells[j].label == "yaw 0 pitch 0") continue;
      if (cells[j].label == "neutral" && cells[i].label == "yaw 0 pitch 0") continue;
      EXPECT_GT(mean_abs_diff(tiles[i], tiles[j]), 0.03)
          << cells[i].label << " vs " << cells[j].label;
    }
  }
}

}  // namespace
}  // namespace toonface::avatar
