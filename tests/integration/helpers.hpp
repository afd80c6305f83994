#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "tests/support/process.hpp"

namespace toonface::testing {

struct VideoProbe {
  int width = 0;
  int height = 0;
  double fps = 0;
  double duration_s = 0;
  long frames = 0;
  std::string codec;
};

// ffprobe's view of the first video stream (counting the frames).
inline std::optional<VideoProbe> probe(const std::string& path, const std::filesystem::path& dir) {
  const auto r =
      run("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
          "stream=codec_name,width,height,r_frame_rate,nb_read_frames:format=duration "
          "-of json " +
              shell_quote(path),
          dir, "ffprobe");
  if (r.exit_code != 0) return std::nullopt;
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  if (j.is_discarded() || j["streams"].empty()) return std::nullopt;
  const auto& s = j["streams"][0];
  VideoProbe p;
  p.codec = s.value("codec_name", "");
  p.width = s.value("width", 0);
  p.height = s.value("height", 0);
  const std::string rate = s.value("r_frame_rate", "0/1");
  const auto slash = rate.find('/');
  p.fps = std::stod(rate.substr(0, slash)) / std::stod(rate.substr(slash + 1));
  p.frames = std::stol(s.value("nb_read_frames", "0"));
  p.duration_s = std::stod(j["format"].value("duration", "0"));
  return p;
}

inline double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = a.size();
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// The render loop's counts from the last end report in a log ("rendered R,
// late ticks L", daemon/commands.cpp). Paced runs tick by the clock, so
// R + L is the run's length in output frames whatever the machine's speed;
// R alone is how many of them this machine managed.
struct RenderCounts {
  long rendered = 0;
  long late_ticks = 0;
  long ticks() const { return rendered + late_ticks; }
};
inline std::optional<RenderCounts> render_counts(const std::string& log) {
  static const std::regex report("rendered (\\d+), late ticks (\\d+)");
  std::optional<RenderCounts> last;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), report); it != std::sregex_iterator();
       ++it)
    last = RenderCounts{std::stol((*it)[1]), std::stol((*it)[2])};
  return last;
}

// Lines of stderr that are toonface's own error lines ("toonface: ...").
inline std::vector<std::string> error_lines(const std::string& err) {
  std::vector<std::string> out;
  for (const auto& line : lines_of(err))
    if (line.rfind("toonface: ", 0) == 0) out.push_back(line);
  return out;
}

}  // namespace toonface::testing
