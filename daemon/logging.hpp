// Logging to stderr, in a form journald keeps: when stderr is the journal
// (JOURNAL_STREAM names it, systemd.exec(5)) each line starts with its syslog
// priority "<N>", so journald records the level and adds its own timestamp;
// elsewhere, lines carry a time and a level name.
//
// A command's own one-line messages ("toonface: MESSAGE": the failure it
// ends with, or a warning it carries on after) go through the same sink, so
// under journald they carry a priority too and never interleave with log
// lines.
#pragma once

#include <string>

namespace toonface::daemon {

// Whether $JOURNAL_STREAM ("DEVICE:INODE", decimal) names the file stderr is
// open on. A stale or inherited value (stderr redirected since) is not
// trusted: then the lines are for a person.
bool stderr_is_journal();

// Call once, from the main thread before starting others (main does). Requires
// a level accepted by validate_config (trace..error).
void setup_logging(const std::string& level);
// Requires setup_logging() first. Applies to log lines, never to the
// command's own lines below.
void set_log_level(const std::string& level);

// "toonface: MESSAGE" at error priority: the one line a failing command
// prints. Printed whatever the log level (and before setup_logging(), plain).
void print_error(const std::string& message);
// "toonface: MESSAGE" at warning priority: a problem the command carries on
// after (e.g. --preview without a display).
void print_warning(const std::string& message);

}  // namespace toonface::daemon
