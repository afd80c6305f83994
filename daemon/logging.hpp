// Logging to stderr, in a form journald keeps: under systemd (JOURNAL_STREAM
// set) each line starts with its syslog priority "<N>", so journald records
// the level and adds its own timestamp; on a terminal, lines carry a time
// and a level name.
#pragma once

#include <string>

namespace toonface::daemon {

// Requires a level accepted by validate_config (trace..error). Call from the
// main thread before starting others; set_log_level may be called later.
void setup_logging(const std::string& level);
void set_log_level(const std::string& level);

}  // namespace toonface::daemon
