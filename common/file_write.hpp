// Writing a whole file so that nobody ever reads half of it.
#pragma once

#include <sys/types.h>

#include <string>
#include <string_view>

#include "common/result.hpp"

namespace toonface {

// Writes `text` to a temporary file beside `path` and renames it into
// place: a reader sees the old file or the whole new one, and a failure
// (a full disk, a stop) leaves no partial file. The temporary's name is
// mkstemp's (O_CREAT | O_EXCL: a symlink planted under it is never
// followed), and rename() replaces a symlink at `path` rather than writing
// through it. Errors: "PATH: cannot write WHAT: reason". Any thread.
Status write_file_replacing(const std::string& path, std::string_view text, std::string_view what,
                            mode_t mode = 0644);

}  // namespace toonface
