// The daemon's pipeline parts across restarts (`toonface run`).
//
// A reload that needs a restart (a change to [input], [output], [tracker],
// avatar.rig or avatar.background) makes only the parts whose settings
// changed, while the running pipeline goes on; the other parts carry over
// into the next run: the camera stays open, a file output keeps growing, an
// RTP stream keeps its SDP. Only once everything the new config needs is
// made is the running pipeline stopped and the new parts put in; when
// anything fails, the reload is refused and leaves nothing behind (no file,
// no device held), and the running pipeline never stopped.
//
//   signal/reload thread   prepare_restart()  the running pipeline goes on
//   render loop's thread   run_pipeline_keeping_parts() returns, then
//                          commit_restart() (it makes the renderer: its GL
//                          context is current there), then runs again
//
// What cannot be made beside the running parts is made at the commit: a
// camera the running pipeline holds (the same device with new settings), a
// V4L2 or RTP output opened again with new settings (after its old self
// closed; checked beforehand). Should the camera then not open, the pipeline
// waits for it, as at a start without it.
//
// An output that cannot open at the start (a virtual camera whose module is
// not loaded yet, a folder not there) does not stop the daemon: it is said
// once, the others run, and it is tried again every
// output.reopen_interval_ms (a restart that carries everything else over,
// once it opens; 0: left out until the next reload). A reload that names an
// output that cannot open is refused, as any other part that cannot be made.
//
// File outputs are never overwritten: a file target whose settings changed
// is finalized, and the next run writes the next numbered name, NAME-2.EXT,
// NAME-3.EXT, ...; a start that finds NAME.EXT already there does the same.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avatar/rig.hpp"
#include "common/result.hpp"
#include "daemon/config.hpp"
#include "daemon/pipeline.hpp"

namespace toonface::daemon {

// The parts of the daemon's current pipeline, with what they were made of.
// Owned by the render loop's thread.
struct RunningParts {
  Config config;
  PipelineParts parts;
  std::vector<std::string> sink_keys;        // per sink of parts.sinks: its target and settings
  std::vector<std::string> sink_files;       // per sink: the file it writes ("" for RTP, V4L2)
  std::vector<std::string> missing_targets;  // outputs that could not open, tried again
};

// What prepare_restart() reads of the running parts: a copy, taken by the
// thread that commits, since the preparation runs beside the pipeline.
struct RunningSummary {
  Config config;
  std::vector<std::string> sink_keys;
  std::vector<std::string> missing_targets;
};
RunningSummary summary_of(const RunningParts& running);

// One output of the next run, in the order of the next config's targets.
struct NextSink {
  enum class From { kRunning, kOpened, kAtCommit };
  From from = From::kOpened;
  std::string target;  // the config's URL
  std::string key;
  std::size_t running_index = 0;        // kRunning: which of the running sinks
  std::unique_ptr<io::FrameSink> sink;  // kOpened
  std::string file;                     // kOpened file outputs: the file it writes
  io::OutputSpec spec;                  // kAtCommit
};

// Made by prepare_restart(), put in by commit_restart() or dropped by
// discard(). Move-only.
struct NextParts {
  Config config;
  bool new_source = false;  // [input] changed
  // With new_source: the new source; or null, and then opened at the commit
  // (source_at_commit: the camera the running pipeline holds) or waited for
  // (a camera missing at the start).
  std::unique_ptr<io::FrameSource> source;
  bool source_at_commit = false;
  std::unique_ptr<tracker::FaceTracker> tracker;  // null: the running one
  std::optional<avatar::Rig> rig;                 // set: a new renderer with it
  std::vector<NextSink> sinks;
  // Outputs that could not open (FailedOutput::kLeaveOut), not in `sinks`.
  std::vector<std::string> missing_targets;
};

// What prepare_restart() does with an output that cannot open: a reload is
// refused (kRefuse); the start and the retries of missing outputs run
// without it (kLeaveOut).
enum class FailedOutput { kRefuse, kLeaveOut };

// Whether the change from `running` to `next` needs new parts (a restart),
// rather than being applied live ([avatar]'s mapper settings, [log]).
bool needs_restart(const Config& running, const Config& next);

// Makes what `next` needs that the running parts cannot give. Any thread;
// the running pipeline goes on meanwhile. `cancelled` (may be empty) is
// asked between the slow steps. An error names the part (a missing source,
// a rig that is not a rig, a file that cannot be created): the reload is
// refused, and nothing of it is left.
Result<NextParts> prepare_restart(const Config& next, const RunningSummary& running,
                                  const std::function<bool()>& cancelled,
                                  FailedOutput failed_output = FailedOutput::kRefuse);

// The first start, on the render loop's thread: every part is made. A
// camera that is not there is no error: the source stays null and the
// capture thread waits for it (logged here, once); nor is an output that
// cannot open (left out, logged once, tried again). Other failures (a file
// input, a model, a rig) are returned, and nothing is left behind.
Result<RunningParts> start_parts(const Config& config);

// On the render loop's thread, the running pipeline stopped (its parts held
// in `running`): puts `next` in. Fails only when the new renderer cannot be
// made; then `running` is as it was and `next` is discarded.
Status commit_restart(RunningParts& running, NextParts next);

// Drops parts that will not run: their new files are removed.
void discard(NextParts& next);

// The file a daemon's file target writes: `target` when nothing is there
// yet, else NAME-N.EXT, N one more than the highest number there (2 at
// least). The name is taken (created empty, O_EXCL) before it is returned,
// so two daemons never share one; a folder that is missing or unwritable
// gives back `target`, for the sink's open to report.
std::string next_recording_path(const std::string& target);

}  // namespace toonface::daemon
