// Reading the files toonface is pointed at (the config, rigs, model files):
// regular files only, and no bigger than their kind ever is.
//
// Why: a FIFO or a device blocks a plain open()/read() for ever (the daemon
// cannot even be stopped), a folder reads as an empty file (a config full of
// defaults), and /dev/zero or a runaway file would be read until memory runs
// out. Every reader of such a file goes through these two functions, which
// never block on the open (O_NONBLOCK) and look at what was opened (fstat),
// so a file swapped between a check and the read cannot slip through.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "common/result.hpp"

namespace toonface {

// The size limits, each well above the largest real file of its kind:
// the documented config is 10 kB, a rig 30 kB, the largest JSON model
// (emotion_svm.json) 2.7 MB, dlib's shape predictor 100 MB.
inline constexpr std::uintmax_t kMaxConfigBytes = std::uintmax_t{1} << 20;       // 1 MiB
inline constexpr std::uintmax_t kMaxRigBytes = std::uintmax_t{16} << 20;         // 16 MiB
inline constexpr std::uintmax_t kMaxJsonModelBytes = std::uintmax_t{64} << 20;   // 64 MiB
inline constexpr std::uintmax_t kMaxDlibModelBytes = std::uintmax_t{512} << 20;  // 512 MiB

// The whole of a regular file of at most max_bytes. `what` names the kind
// of file in errors ("config file"), which name the path and the problem:
//   "x.toml: cannot read the config file: No such file or directory"
//   "conf.d: the config file is a folder, not a regular file"
//   "/dev/zero: the rig file is a character device, not a regular file"
//   "big.json: the model file is larger than its limit of 64 MiB"
// Any thread; never blocks on a FIFO or device, never throws.
Result<std::string> read_regular_file(const std::string& path, std::uintmax_t max_bytes,
                                      std::string_view what);

// The same checks for a file a library then reads itself (dlib's models):
// success when `path` is a regular file of at most max_bytes.
Status check_regular_file(const std::string& path, std::uintmax_t max_bytes, std::string_view what);

// What kind of file a stat() mode that is not a regular file names ("a
// folder", "a FIFO", ...), for errors such as "X is a FIFO, not a video file".
const char* special_file_kind(unsigned int st_mode);

}  // namespace toonface
