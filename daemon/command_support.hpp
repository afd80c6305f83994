// Pieces the subcommands share (daemon/commands.cpp defines them). Each
// reports its failure itself, as one line on stderr, or returns it.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>

#include "common/result.hpp"
#include "daemon/config.hpp"
#include "tracker/face_tracker.hpp"

namespace toonface::daemon {

// --config's settings, or the defaults when `path` is empty; the log level
// is applied. A config that does not load is reported; nullopt then.
std::optional<Config> config_or_report(const std::string& path);

// The tracker of the config's [tracker], or null after reporting why.
std::unique_ptr<tracker::FaceTracker> create_tracker_or_report(const Config& config);

// An image, or why not, in one line naming the file (OpenCV itself would
// only log a warning and return an empty image). `imread_flags`: OpenCV's
// cv::IMREAD_* (colour: BGR, CV_8UC3).
Result<cv::Mat> read_image(const std::string& path, int imread_flags);
Result<cv::Mat> read_gray_image(const std::string& path);

// Writes each cell's label (`cells`, avatar::render_sheet()'s) in its lower
// left corner of a contact sheet (any channel order), light on a dark
// outline so it reads on any background.
void label_sheet(cv::Mat& sheet, const std::vector<avatar::SheetCell>& cells, int cell_width_px,
                 int cell_height_px);

}  // namespace toonface::daemon
