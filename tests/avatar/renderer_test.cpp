// Renders the real character with OSMesa (headless) and checks what a viewer
// would see: mirror symmetry, blinking, the mouth opening, roll, sizes.
#include "avatar/renderer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "avatar/character.hpp"
#include "avatar/scene.hpp"

namespace toonface::avatar {
namespace {

std::unique_ptr<Renderer> make_renderer(int width, int height,
                                        std::array<int, 4> bg = {48, 160, 96, 255},
                                        bool antialias = true) {
  RenderSettings settings;
  settings.width_px = width;
  settings.height_px = height;
  settings.background_rgba = bg;
  settings.antialias = antialias;
  auto renderer = Renderer::create(settings);
  EXPECT_TRUE(renderer.ok()) << (renderer.ok() ? "" : renderer.error().message);
  if (!renderer.ok()) return nullptr;
  return std::move(renderer).value();
}

// A deep copy of the view as an OpenCV RGBA image.
cv::Mat render_mat(Renderer& renderer, const RigParams& params) {
  const ImageView view = renderer.render(params);
  EXPECT_EQ(view.format, PixelFormat::kRgba32);
  cv::Mat wrapped(view.height_px, view.width_px, CV_8UC4, const_cast<std::uint8_t*>(view.data),
                  static_cast<std::size_t>(view.stride_bytes));
  return wrapped.clone();
}

void write_png(const std::string& path, const cv::Mat& rgba) {
  cv::Mat bgra;
  cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
  cv::imwrite(path, bgra);
}

Rgba fill_of(const std::string& part_name) {
  for (const Part& part : default_character().parts) {
    if (part.name == part_name) return part.fill;
  }
  ADD_FAILURE() << "no part " << part_name;
  return {};
}

// Pixels within `tolerance` (per channel, 0..255) of an opaque colour.
cv::Mat mask_of(const cv::Mat& rgba, Rgba colour, int tolerance = 6) {
  const cv::Scalar c(colour.r * 255, colour.g * 255, colour.b * 255, 255);
  cv::Mat mask;
  cv::inRange(rgba, c - cv::Scalar::all(tolerance), c + cv::Scalar::all(tolerance), mask);
  return mask;
}

int count_of(const cv::Mat& rgba, Rgba colour) {
  return cv::countNonZero(mask_of(rgba, colour));
}

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const cv::Scalar m = cv::mean(diff);
  return (m[0] + m[1] + m[2]) / 3;
}

cv::Point2d centroid(const cv::Mat& mask) {
  const cv::Moments m = cv::moments(mask, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

TEST(AvatarRenderer, UsesLlvmpipe) {
  auto renderer = make_renderer(64, 48);
  ASSERT_TRUE(renderer);
  EXPECT_NE(renderer->gl_renderer().find("llvmpipe"), std::string::npos) << renderer->gl_renderer();
}

TEST(AvatarRenderer, RejectsBadSettings) {
  RenderSettings settings;
  settings.width_px = 8;
  auto small = Renderer::create(settings);
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.error().message.find("8x480"), std::string::npos) << small.error().message;
  settings.width_px = 640;
  settings.background_rgba = {0, 0, 300, 255};
  EXPECT_FALSE(Renderer::create(settings).ok());
}

TEST(AvatarRenderer, BackgroundIsTheConfiguredColour) {
  auto renderer = make_renderer(160, 120, {10, 20, 200, 255});
  ASSERT_TRUE(renderer);
  const cv::Mat img = render_mat(*renderer, {});
  for (cv::Point corner : {cv::Point(0, 0), cv::Point(159, 0), cv::Point(0, 50)}) {
    EXPECT_EQ(img.at<cv::Vec4b>(corner), cv::Vec4b(10, 20, 200, 255)) << corner;
  }
  // And the character covers the middle.
  EXPECT_NE(img.at<cv::Vec4b>(60, 80), cv::Vec4b(10, 20, 200, 255));
}

TEST(AvatarRenderer, TransparentBackgroundKeepsStraightAlpha) {
  auto renderer = make_renderer(320, 240, {0, 0, 0, 0});
  ASSERT_TRUE(renderer);
  const cv::Mat img = render_mat(*renderer, {});
  EXPECT_EQ(img.at<cv::Vec4b>(0, 0)[3], 0);
  const Rgba skin = fill_of("face");
  const cv::Mat skin_mask = mask_of(img, skin);
  EXPECT_GT(cv::countNonZero(skin_mask), 5000);
  // Partly covered pixels at the hair's outer edge carry the stroke's colour,
  // not a darkened (premultiplied) one.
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

TEST(AvatarRenderer, YawMirrorsAcrossTheVerticalAxis) {
  auto renderer = make_renderer(320, 240);
  ASSERT_TRUE(renderer);
  RigParams left, right;
  left.yaw_deg = 25;
  right.yaw_deg = -25;
  const cv::Mat a = render_mat(*renderer, left);
  const cv::Mat b = render_mat(*renderer, right);
  cv::Mat b_flipped;
  cv::flip(b, b_flipped, 1);
  const double mirrored = mean_abs_diff(a, b_flipped);
  const double direct = mean_abs_diff(a, b);
  std::printf("yaw +-25: mean abs diff direct %.2f, mirrored %.2f\n", direct, mirrored);
  EXPECT_GT(direct, 8.0);
  EXPECT_LT(mirrored, 1.0);
  EXPECT_LT(mirrored * 10, direct);
}

TEST(AvatarRenderer, PositiveYawMovesTheFaceTowardTheImageLeft) {
  auto renderer = make_renderer(320, 240);
  ASSERT_TRUE(renderer);
  const Rgba mouth = fill_of("mouth");
  RigParams params;
  params.mouth_open = 1;
  const double x_rest = centroid(mask_of(render_mat(*renderer, params), mouth)).x;
  params.yaw_deg = 25;
  const double x_turned = centroid(mask_of(render_mat(*renderer, params), mouth)).x;
  EXPECT_LT(x_turned, x_rest - 10);
}

TEST(AvatarRenderer, TheFarEarGoesBehindTheHairWhenTurned) {
  const SceneBuilder scene(default_character(), 320, 240, true);
  auto index_of = [](const std::vector<std::string>& order, const std::string& name) {
    return std::find(order.begin(), order.end(), name) - order.begin();
  };
  RigParams params;
  auto rest = scene.draw_order(params);
  EXPECT_GT(index_of(rest, "ear_left"), index_of(rest, "hair_back"));
  EXPECT_GT(index_of(rest, "ear_right"), index_of(rest, "hair_back"));
  params.yaw_deg = 35;  // turned to the image's left: the left ear is far
  auto turned = scene.draw_order(params);
  EXPECT_LT(index_of(turned, "ear_left"), index_of(turned, "hair_back"));
  EXPECT_GT(index_of(turned, "ear_right"), index_of(turned, "hair_back"));
}

TEST(AvatarRenderer, ClosedEyesHideTheEyeWhites) {
  auto renderer = make_renderer(640, 480);
  ASSERT_TRUE(renderer);
  const Rgba white = fill_of("eye_white_left");
  RigParams params;
  const cv::Mat open = render_mat(*renderer, params);
  params.eye_open_left = params.eye_open_right = 0;
  const cv::Mat closed = render_mat(*renderer, params);
  const int white_open = count_of(open, white);
  const int white_closed = count_of(closed, white);
  std::printf("eye-white pixels: open %d, closed %d\n", white_open, white_closed);
  EXPECT_GT(white_open, 400);
  EXPECT_LT(white_closed, white_open / 20);
  // Only the eye region changes.
  cv::Mat diff;
  cv::absdiff(open, closed, diff);
  cv::cvtColor(diff, diff, cv::COLOR_RGBA2GRAY);
  const cv::Rect changed = cv::boundingRect(diff > 10);
  const FrameLayout layout = layout_for(640, 480);
  EXPECT_LT(changed.height, 0.6 * layout.px_per_unit);
  EXPECT_NEAR(changed.y + changed.height / 2.0, layout.centre_y_px, 0.2 * layout.px_per_unit);
}

TEST(AvatarRenderer, OneEyeClosesAlone) {
  auto renderer = make_renderer(320, 240);
  ASSERT_TRUE(renderer);
  const Rgba white = fill_of("eye_white_left");
  RigParams params;
  params.eye_open_left = 0;  // the image's left eye
  const cv::Mat wink = render_mat(*renderer, params);
  const cv::Mat mask = mask_of(wink, white);
  const int left_half = cv::countNonZero(mask(cv::Rect(0, 0, 160, 240)));
  const int right_half = cv::countNonZero(mask(cv::Rect(160, 0, 160, 240)));
  EXPECT_LT(left_half * 20, right_half);
}

TEST(AvatarRenderer, MouthInteriorGrowsAsTheMouthOpens) {
  auto renderer = make_renderer(640, 480);
  ASSERT_TRUE(renderer);
  const Rgba mouth = fill_of("mouth");
  std::vector<int> counts;
  for (double open : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    RigParams params;
    params.mouth_open = open;
    counts.push_back(count_of(render_mat(*renderer, params), mouth));
  }
  std::printf("mouth interior pixels: %d %d %d %d %d\n", counts[0], counts[1], counts[2], counts[3],
              counts[4]);
  EXPECT_LT(counts[0], 20);
  for (std::size_t i = 1; i < counts.size(); ++i) EXPECT_GT(counts[i], counts[i - 1]) << i;
  EXPECT_GT(counts.back(), 300);
}

TEST(AvatarRenderer, SmileLiftsTheMouthCorners) {
  auto renderer = make_renderer(640, 480);
  ASSERT_TRUE(renderer);
  const Rgba mouth = fill_of("mouth");
  RigParams params;
  params.smile = 1;
  const cv::Mat mask = mask_of(render_mat(*renderer, params), mouth);
  const cv::Rect box = cv::boundingRect(mask);
  ASSERT_GT(box.width, 10);
  // A smile's interior is a crescent: its centre column reaches lower than
  // columns near the corners.
  auto lowest = [&](int x) {
    for (int y = mask.rows - 1; y >= 0; --y)
      if (mask.at<std::uint8_t>(y, x)) return y;
    return -1;
  };
  const int centre = lowest(box.x + box.width / 2);
  const int near_corner = lowest(box.x + box.width / 8);
  EXPECT_GT(centre, near_corner + 2);
}

TEST(AvatarRenderer, BrowsRise) {
  auto renderer = make_renderer(320, 240);
  ASSERT_TRUE(renderer);
  const Rgba brow = fill_of("brow_left");
  // Above the left eye, below the fringe: only the brow has its colour there.
  const FrameLayout layout = layout_for(320, 240);
  const cv::Rect region(static_cast<int>(layout.centre_x_px - 0.65 * layout.px_per_unit),
                        static_cast<int>(layout.centre_y_px - 0.45 * layout.px_per_unit),
                        static_cast<int>(0.55 * layout.px_per_unit),
                        static_cast<int>(0.35 * layout.px_per_unit));
  auto brow_y = [&](const RigParams& params) {
    const cv::Mat img = render_mat(*renderer, params);
    const cv::Mat mask = mask_of(img(region), brow);
    EXPECT_GT(cv::countNonZero(mask), 20);
    return centroid(mask).y;
  };
  RigParams params;
  const double y_rest = brow_y(params);
  params.brow_left = params.brow_right = 1;
  const double y_raised = brow_y(params);
  EXPECT_LT(y_raised, y_rest - 4);
}

// The line between the two pupils turns with roll (clockwise in the image for
// roll > 0, i.e. a positive angle with y pointing down).
double pupil_line_deg(const cv::Mat& img) {
  const cv::Mat mask = mask_of(img, fill_of("pupil_left"));
  const cv::Point2d all = centroid(mask);
  cv::Mat left = mask.clone(), right = mask.clone();
  const int split = static_cast<int>(std::lround(all.x));
  left(cv::Rect(split, 0, mask.cols - split, mask.rows)).setTo(0);
  right(cv::Rect(0, 0, split, mask.rows)).setTo(0);
  const cv::Point2d l = centroid(left), r = centroid(right);
  return std::atan2(r.y - l.y, r.x - l.x) * 180 / std::numbers::pi;
}

TEST(AvatarRenderer, RollTurnsTheHeadByTheAskedAngle) {
  auto renderer = make_renderer(320, 240);
  ASSERT_TRUE(renderer);
  for (double roll : {-25.0, -10.0, 0.0, 15.0, 30.0}) {
    RigParams params;
    params.roll_deg = roll;
    const double measured = pupil_line_deg(render_mat(*renderer, params));
    std::printf("roll %.0f -> pupil line %.2f deg\n", roll, measured);
    EXPECT_NEAR(measured, roll, 2.0);
  }
}

TEST(AvatarRenderer, RendersAtSmallAndLargeSizes) {
  for (auto [w, h] : {std::pair{16, 16}, std::pair{1920, 1080}, std::pair{640, 480}}) {
    auto renderer = make_renderer(w, h);
    ASSERT_TRUE(renderer);
    const ImageView view = renderer->render({});
    EXPECT_EQ(view.width_px, w);
    EXPECT_EQ(view.height_px, h);
    EXPECT_EQ(view.stride_bytes, w * 4);
    const cv::Mat img(h, w, CV_8UC4, const_cast<std::uint8_t*>(view.data));
    // The face fills a similar share of the frame at every size.
    const Rgba skin = fill_of("face");
    const cv::Scalar c(skin.r * 255, skin.g * 255, skin.b * 255, 255);
    cv::Mat near_skin;
    cv::inRange(img, c - cv::Scalar(30, 30, 30, 0), c + cv::Scalar(30, 30, 30, 0), near_skin);
    const double share = cv::countNonZero(near_skin) / static_cast<double>(w * h);
    EXPECT_GT(share, 0.06) << w << "x" << h;
    EXPECT_LT(share, 0.4) << w << "x" << h;
  }
}

TEST(AvatarRenderer, TwoRenderersInOneThreadStaySeparate) {
  auto a = make_renderer(64, 64, {255, 0, 0, 255});
  auto b = make_renderer(96, 48, {0, 0, 255, 255});
  ASSERT_TRUE(a && b);
  const cv::Mat img_a = render_mat(*a, {});
  const cv::Mat img_b = render_mat(*b, {});
  const cv::Mat img_a2 = render_mat(*a, {});
  EXPECT_EQ(img_a.at<cv::Vec4b>(0, 0), cv::Vec4b(255, 0, 0, 255));
  EXPECT_EQ(img_b.at<cv::Vec4b>(0, 0), cv::Vec4b(0, 0, 255, 255));
  EXPECT_EQ(mean_abs_diff(img_a, img_a2), 0.0);
}

TEST(AvatarRenderer, AntialiasingSoftensEdges) {
  auto smooth = make_renderer(320, 240, {48, 160, 96, 255}, true);
  auto hard = make_renderer(320, 240, {48, 160, 96, 255}, false);
  ASSERT_TRUE(smooth && hard);
  // Count distinct colours: hard edges have only the palette.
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
  std::printf("distinct colours: AA %ld, no AA %ld\n", static_cast<long>(n_smooth),
              static_cast<long>(n_hard));
  EXPECT_GT(n_smooth, 4 * n_hard);
}

// Contact sheet for a person to look at: yaw across, pitch down, then a row of
// expressions. Writes /tmp/avatar_sheet.png (or $TOONFACE_AVATAR_SHEET).
TEST(AvatarRenderer, ContactSheetTilesDiffer) {
  constexpr int kW = 240, kH = 180;
  auto renderer = make_renderer(kW, kH);
  ASSERT_TRUE(renderer);
  std::vector<std::vector<RigParams>> rows;
  for (double pitch : {20.0, 0.0, -20.0}) {
    std::vector<RigParams> row;
    for (double yaw : {-30.0, -15.0, 0.0, 15.0, 30.0}) {
      RigParams p;
      p.yaw_deg = yaw;
      p.pitch_deg = pitch;
      row.push_back(p);
    }
    rows.push_back(row);
  }
  std::vector<RigParams> expressions(5);
  expressions[0].smile = 1;
  expressions[1].mouth_open = 1;
  expressions[1].brow_left = expressions[1].brow_right = 1;
  expressions[2].eye_open_left = expressions[2].eye_open_right = 0;
  expressions[2].smile = 0.7;
  expressions[3].eye_open_left = 0;
  expressions[3].smile = 0.5;
  expressions[3].roll_deg = -12;
  expressions[4].mouth_open = 0.4;
  expressions[4].roll_deg = 20;
  expressions[4].yaw_deg = 20;
  rows.push_back(expressions);

  cv::Mat sheet(kH * static_cast<int>(rows.size()), kW * 5, CV_8UC4);
  std::vector<cv::Mat> tiles;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      cv::Mat tile = render_mat(*renderer, rows[r][c]);
      tile.copyTo(sheet(cv::Rect(static_cast<int>(c) * kW, static_cast<int>(r) * kH, kW, kH)));
      tiles.push_back(tile);
    }
  }
  const char* env = std::getenv("TOONFACE_AVATAR_SHEET");
  write_png(env != nullptr ? env : "/tmp/avatar_sheet.png", sheet);
  for (std::size_t i = 0; i < tiles.size(); ++i)
    for (std::size_t j = i + 1; j < tiles.size(); ++j)
      EXPECT_GT(mean_abs_diff(tiles[i], tiles[j]), 0.3) << i << " vs " << j;
}

// Not a check: prints frame times. Run with --gtest_also_run_disabled_tests.
TEST(AvatarRenderer, DISABLED_FrameTimes) {
  for (auto [w, h] : {std::pair{640, 480}, std::pair{1280, 720}}) {
    for (bool aa : {true, false}) {
      auto renderer = make_renderer(w, h, {48, 160, 96, 255}, aa);
      ASSERT_TRUE(renderer);
      SceneBuilder scene(default_character(), w, h, aa);
      std::vector<double> ms, cpu_ms;
      std::size_t vertex_count = 0;
      for (int i = -20; i < 300; ++i) {  // the first frames pay for shader JIT
        RigParams p;
        p.yaw_deg = 30 * std::sin(i * 0.05);
        p.mouth_open = 0.5 + 0.5 * std::sin(i * 0.13);
        p.eye_open_left = p.eye_open_right = 0.5 + 0.5 * std::cos(i * 0.07);
        const auto t0 = std::chrono::steady_clock::now();
        renderer->render(p);
        const auto t1 = std::chrono::steady_clock::now();
        vertex_count = scene.build(p).size();
        const auto t2 = std::chrono::steady_clock::now();
        if (i < 0) continue;
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        cpu_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
      }
      std::sort(ms.begin(), ms.end());
      std::sort(cpu_ms.begin(), cpu_ms.end());
      std::printf(
          "%dx%d AA %d: frame median %.2f ms, p99 %.2f ms; of which CPU tessellation median "
          "%.2f ms; %zu vertices\n",
          w, h, aa, ms[ms.size() / 2], ms[ms.size() * 99 / 100], cpu_ms[cpu_ms.size() / 2],
          vertex_count);
    }
  }
}

}  // namespace
}  // namespace toonface::avatar
