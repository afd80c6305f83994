// The contact sheets' cell labels (daemon/command_support.hpp).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "avatar/sheet.hpp"
#include "daemon/command_support.hpp"

namespace toonface::daemon {
namespace {

// Light pixels (a label's letters) in the rectangle.
int light_pixels(const cv::Mat& sheet, cv::Rect r) {
  int n = 0;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) n += sheet.at<cv::Vec4b>(y, x)[1] > 200;
  return n;
}

TEST(SheetLabels, EveryCellGetsItsLabelInItsLowerLeftCornerAndNothingElseChanges) {
  const int cw = 240, ch = 180;
  const int cells = static_cast<int>(avatar::sheet_cells().size());
  const int rows = (cells + avatar::kSheetColumns - 1) / avatar::kSheetColumns;
  cv::Mat sheet(rows * ch, avatar::kSheetColumns * cw, CV_8UC4, cv::Scalar(60, 90, 60, 255));
  label_sheet(sheet, avatar::sheet_cells(), cw, ch);
  for (int k = 0; k < cells; ++k) {
    const int x0 = (k % avatar::kSheetColumns) * cw, y0 = (k / avatar::kSheetColumns) * ch;
    EXPECT_GT(light_pixels(sheet, {x0, y0 + ch - ch / 5, cw / 2, ch / 5}), 20) << "cell " << k;
    // The drawing's part of the cell (all but its bottom fifth) is untouched.
    EXPECT_EQ(light_pixels(sheet, {x0, y0, cw, ch - ch / 5}), 0) << "cell " << k;
  }
  // Longer labels are longer: "yaw -30 pitch 20" against "blink".
  const int blink = 26;  // 25 grid cells, then neutral, blink, ...
  ASSERT_EQ(avatar::sheet_cells()[blink].label, "blink");
  EXPECT_GT(light_pixels(sheet, {cw / 4, ch - ch / 5, cw / 2, ch / 5}),
            light_pixels(
                sheet, {(blink % 5) * cw + cw / 4, (blink / 5 + 1) * ch - ch / 5, cw / 2, ch / 5}));
}

}  // namespace
}  // namespace toonface::daemon
