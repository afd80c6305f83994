#include "daemon/daemon_parts.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>

#include "daemon/assemble.hpp"
#include "daemon/portrait_builder.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kV4l2 = "v4l2:";

// A file input may loop, and ends the daemon at its end: never an error.
io::FileSourceOptions daemon_file_input(const InputConfig& input) {
  return io::FileSourceOptions{.realtime = input.realtime, .require_complete = false};
}

bool is_camera(const InputConfig& input) {
  return input.source.starts_with(kV4l2);
}

// Two camera sources on one device (a path and a symlink to it, or two
// settings of one path): the device can be streamed by one of them only.
bool same_camera(const InputConfig& a, const InputConfig& b) {
  if (!is_camera(a) || !is_camera(b)) return false;
  if (a.source == b.source) return true;
  struct stat sa {
  }, sb{};
  return ::stat(a.source.c_str() + kV4l2.size(), &sa) == 0 &&
         ::stat(b.source.c_str() + kV4l2.size(), &sb) == 0 && S_ISCHR(sa.st_mode) &&
         S_ISCHR(sb.st_mode) && sa.st_rdev == sb.st_rdev;
}

// What an output is made of: one kept across a restart has the same.
std::string sink_key(const io::OutputSpec& spec, const OutputConfig& output) {
  std::string key = spec.target + '|' + std::to_string(output.width_px) + 'x' +
                    std::to_string(output.height_px) + '@' + std::to_string(output.fps);
  if (spec.kind == io::SinkKind::kV4l2) return key + '|' + output.v4l2_format;
  key += '|' + std::to_string(output.bitrate_kbps);
  if (spec.kind == io::SinkKind::kRtp) key += '|' + output.sdp_path;
  return key;
}

bool same_renderer(const Config& a, const Config& b) {
  return a.output.width_px == b.output.width_px && a.output.height_px == b.output.height_px &&
         a.avatar.rig == b.avatar.rig && a.avatar.background_rgba == b.avatar.background_rgba &&
         a.avatar.portrait == b.avatar.portrait;
}

// What open_sink() would refuse in an output opened only at the commit, found
// while the reload can still be refused.
Status check_output_for_commit(const io::OutputSpec& spec, const OutputConfig& output) {
  if (spec.kind == io::SinkKind::kV4l2) {
    struct stat st {};
    if (::stat(spec.target.c_str(), &st) != 0)
      return Error{spec.target + ": " + std::strerror(errno)};
    if (!S_ISCHR(st.st_mode)) return Error{spec.target + ": not a V4L2 device"};
    return Status::success();
  }
  // RTP: the SDP must be writable where it goes.
  const fs::path folder = fs::path(output.sdp_path).parent_path();
  const std::string dir = folder.empty() ? "." : folder.string();
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    return Error{output.sdp_path + ": cannot write the SDP there: " + std::strerror(errno)};
  return Status::success();
}

// The camera could not be opened at a start, or at a commit: the capture
// thread waits for it. Said once; the capture thread logs when it opens.
void log_waiting_for_camera(const InputConfig& input, const Error& why) {
  spdlog::warn(
      "waiting for the camera: {}; showing the idle avatar meanwhile (checking every {} ms)",
      why.message, input.reopen_interval_ms);
}

// An output left out: said once (at the start, or when it first fails at
// a commit); a retry that fails again says nothing more.
void log_missing_output(const std::string& target, const Error& why, const OutputConfig& output,
                        bool already_missing) {
  if (already_missing) {
    spdlog::debug("output {} still cannot open: {}", target, why.message);
  } else if (output.reopen_interval_ms > 0) {
    spdlog::error("output {}: {}; running without it, trying again every {} ms", target,
                  why.message, output.reopen_interval_ms);
  } else {
    spdlog::error("output {}: {}; running without it until the next reload", target, why.message);
  }
}

bool contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

Result<NextParts> prepare(const Config& next, const RunningSummary* running,
                          const std::function<bool()>& cancelled, FailedOutput failed_output) {
  auto stopped = [&] { return cancelled && cancelled(); };
  const Error kCancelled{"the daemon is stopping"};
  NextParts parts;
  parts.config = next;

  // Any error from here on: what was made goes, files and all.
  struct DiscardOnError {
    NextParts& parts;
    bool keep = false;
    ~DiscardOnError() {
      if (!keep) discard(parts);
    }
  } guard{parts};

  parts.new_source = running == nullptr || !(next.input == running->config.input);
  if (parts.new_source) {
    if (running != nullptr && same_camera(next.input, running->config.input)) {
      parts.source_at_commit = true;  // the running pipeline streams it
    } else {
      auto source = make_source_opener(next.input, daemon_file_input(next.input))();
      if (source.ok()) {
        spdlog::info("input: {}", source.value()->info().description);
        parts.source = std::move(source.value());
      } else if (running == nullptr && is_camera(next.input)) {
        log_waiting_for_camera(next.input, source.error());
      } else {
        return source.error();
      }
    }
  }
  if (stopped()) return kCancelled;

  if (running == nullptr || !(next.input == running->config.input) ||
      !(next.tracker == running->config.tracker)) {
    auto face_tracker = create_tracker(next, next.input.realtime);
    if (!face_tracker.ok()) return face_tracker.error();
    parts.tracker = std::move(face_tracker.value());
  }
  if (stopped()) return kCancelled;

  if (running == nullptr || !same_renderer(next, running->config)) {
    auto rig = start_rig(next, kept_portrait_file(next));
    if (!rig.ok()) return rig.error();
    parts.rig = std::move(rig->rig);
    // The organ and colour choices, against the library: a reload naming
    // a variant that is not there is refused here, not after the restart.
    if (next.avatar.is_portrait()) {
      auto checked = PortraitBuilder::create(next.avatar.portrait, "config", "", {});
      if (!checked.ok()) return checked.error();
    }
  }

  std::vector<bool> claimed(running != nullptr ? running->sink_keys.size() : 0, false);
  for (const std::string& target : next.output.targets) {
    auto spec = io::parse_output_url(target);
    if (!spec.ok()) return spec.error();
    NextSink sink;
    sink.target = target;
    sink.key = sink_key(spec.value(), next.output);
    for (std::size_t i = 0; i < claimed.size(); ++i) {
      if (!claimed[i] && running->sink_keys[i] == sink.key) {
        claimed[i] = true;
        sink.from = NextSink::From::kRunning;
        sink.running_index = i;
        break;
      }
    }
    if (sink.from != NextSink::From::kRunning) {
      Status usable = Status::success();
      if (running != nullptr && spec.value().kind != io::SinkKind::kFile) {
        usable = check_output_for_commit(spec.value(), next.output);
        sink.from = NextSink::From::kAtCommit;
        sink.spec = spec.value();
      } else {
        if (spec.value().kind == io::SinkKind::kFile)
          sink.file = next_recording_path(spec.value().target);
        auto opened = open_output(spec.value(), next.output, sink.file);
        if (opened.ok()) {
          sink.sink = std::move(opened.value());
        } else {
          // The name taken for it goes too.
          std::error_code ignored;
          if (!sink.file.empty()) fs::remove(sink.file, ignored);
          usable = opened.error();
        }
      }
      if (!usable.ok()) {
        if (failed_output == FailedOutput::kRefuse) return usable.error();
        log_missing_output(target, usable.error(), next.output,
                           running != nullptr && contains(running->missing_targets, target));
        parts.missing_targets.push_back(target);
        continue;
      }
    }
    parts.sinks.push_back(std::move(sink));
  }
  if (stopped()) return kCancelled;
  guard.keep = true;
  return parts;
}

}  // namespace

RunningSummary summary_of(const RunningParts& running) {
  return RunningSummary{running.config, running.sink_keys, running.missing_targets};
}

bool needs_restart(const Config& running, const Config& next) {
  return !(next.input == running.input) || !(next.output == running.output) ||
         !(next.tracker == running.tracker) || !same_renderer(running, next);
}

Result<NextParts> prepare_restart(const Config& next, const RunningSummary& running,
                                  const std::function<bool()>& cancelled,
                                  FailedOutput failed_output) {
  return prepare(next, &running, cancelled, failed_output);
}

Result<RunningParts> start_parts(const Config& config) {
  auto next = prepare(config, nullptr, {}, FailedOutput::kLeaveOut);
  if (!next.ok()) return next.error();
  RunningParts running;
  running.config = config;
  if (const Status committed = commit_restart(running, std::move(next.value())); !committed.ok())
    return committed.error();
  return running;
}

Status commit_restart(RunningParts& running, NextParts next) {
  if (next.rig) {
    auto renderer = create_renderer(next.config, std::move(next.rig));
    if (!renderer.ok()) {
      discard(next);
      return renderer.error();
    }
    running.parts.renderer = std::move(renderer.value());
  }
  if (next.tracker) running.parts.tracker = std::move(next.tracker);
  if (next.new_source) {
    running.parts.reopen =
        make_source_opener(next.config.input, daemon_file_input(next.config.input));
    if (next.source || !next.source_at_commit) {
      running.parts.source = std::move(next.source);  // null: a camera waited for
    } else {
      // The camera the old settings held: let it go, then open it anew.
      running.parts.source.reset();
      auto opened = running.parts.reopen();
      if (opened.ok()) {
        spdlog::info("input: {}", opened.value()->info().description);
        running.parts.source = std::move(opened.value());
      } else {
        log_waiting_for_camera(next.config.input, opened.error());
      }
    }
  }

  // The outputs not kept are finished first, so that one opened again with
  // new settings (a device, an RTP port and its SDP) starts after its old self.
  std::vector<std::unique_ptr<io::FrameSink>>& old_sinks = running.parts.sinks;
  std::vector<bool> kept(old_sinks.size(), false);
  for (const NextSink& sink : next.sinks)
    if (sink.from == NextSink::From::kRunning) kept[sink.running_index] = true;
  for (std::size_t i = 0; i < old_sinks.size(); ++i) {
    if (kept[i]) continue;
    if (const Status closed = old_sinks[i]->close(); !closed.ok())
      spdlog::error("output: {}", closed.error().message);
    else if (!running.sink_files[i].empty())
      spdlog::info("output {} finished", running.sink_files[i]);
  }
  std::vector<std::unique_ptr<io::FrameSink>> sinks;
  std::vector<std::string> keys, files;
  std::vector<std::string> missing = std::move(next.missing_targets);
  for (NextSink& sink : next.sinks) {
    if (sink.from == NextSink::From::kRunning) {
      sinks.push_back(std::move(old_sinks[sink.running_index]));
      files.push_back(running.sink_files[sink.running_index]);
    } else if (sink.from == NextSink::From::kOpened) {
      sinks.push_back(std::move(sink.sink));
      files.push_back(sink.file);
    } else {
      auto opened = open_output(sink.spec, next.config.output, "");
      if (!opened.ok()) {
        // Checked while the reload could be refused; failing now, it is
        // left out (and tried again) rather than ending the daemon.
        log_missing_output(sink.target, opened.error(), next.config.output,
                           contains(running.missing_targets, sink.target));
        missing.push_back(sink.target);
        continue;
      }
      sinks.push_back(std::move(opened.value()));
      files.emplace_back();
    }
    keys.push_back(sink.key);
  }
  running.parts.sinks = std::move(sinks);
  running.sink_keys = std::move(keys);
  running.sink_files = std::move(files);
  running.missing_targets = std::move(missing);
  running.config = std::move(next.config);
  next.sinks.clear();
  return Status::success();
}

void discard(NextParts& next) {
  for (NextSink& sink : next.sinks)
    if (sink.from == NextSink::From::kOpened) close_and_remove(sink.sink, sink.file);
  next.sinks.clear();
  next.source.reset();
  next.tracker.reset();
  next.rig.reset();
}

std::string next_recording_path(const std::string& target) {
  auto take = [](const fs::path& path) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) ::close(fd);
    return fd >= 0 ? 0 : errno;
  };
  const fs::path path(target);
  const int first = take(path);
  if (first != EEXIST) return target;  // taken, or an error for the sink to report
  const std::string stem = path.stem().string();
  const std::string extension = path.extension().string();
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  // Numbered after the highest one there, so the numbers follow the order
  // of the recordings even after some were deleted.
  long highest = 1;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= stem.size() + 1 + extension.size() || !name.starts_with(stem + '-') ||
        !name.ends_with(extension))
      continue;
    const char* begin = name.data() + stem.size() + 1;
    const char* end_digits = name.data() + name.size() - extension.size();
    long number = 0;
    const auto parsed = std::from_chars(begin, end_digits, number);
    if (parsed.ec == std::errc() && parsed.ptr == end_digits && number > highest) highest = number;
  }
  for (long number = highest + 1;; ++number) {
    const fs::path candidate =
        path.parent_path() / (stem + '-' + std::to_string(number) + extension);
    const int error = take(candidate);
    if (error != EEXIST) return error == 0 ? candidate.string() : target;
  }
}

}  // namespace toonface::daemon
