// Where toonface keeps what it derives from read-only model files, so a
// start does not redo it: dlib's shape predictor repacked
// (landmark_fitter.cpp), dlib's face detector decoded (detector.cpp).
// Starting took 1.3 s natively and ~45 s in the emulated V4L2 test guest,
// most of it spent on those two.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>

namespace toonface::tracker {

// $CACHE_DIRECTORY (systemd's CacheDirectory=), else $XDG_CACHE_HOME/toonface,
// else $HOME/.cache/toonface; nullopt when none is set. The folder may not
// exist yet. Thread-safe (reads the environment only).
std::optional<std::filesystem::path> model_cache_dir();

// Creates the folder if needed, writes `file` under a unique temporary name
// with `write` and renames it into place, so another process never reads
// half a file. False (and nothing left behind) when `write` or any file
// operation fails: a cache that cannot be written only costs the next start
// its time. A writer killed while writing leaves its temporary file (4-11
// MB); every call first removes those of writers that are gone (each writer
// holds a lock on its own while it lives). Thread-safe; concurrent writers
// of one file leave one of their files.
bool write_cache_file(const std::filesystem::path& file,
                      const std::function<bool(std::ostream&)>& write);

}  // namespace toonface::tracker
