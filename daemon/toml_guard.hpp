// What a config's text is checked for before toml++ sees it.
//
// Why: Debian 12's toml++ 3.3.0 assumes things of its input that invalid
// TOML breaks; each is an assertion (an abort) in a debug build of toml++,
// and in the release build toonface links either undefined behaviour
// (__builtin_unreachable) or code running on past a broken assumption:
//   - a non-ASCII character outside a string or comment ("\xd1\x8f", U+044F)
//     reaches a __builtin_unreachable() in its whitespace classification
//     (is_non_ascii_horizontal_whitespace: U+00A1..U+0499, U+2CFE..U+30F7);
//   - a table header with no key after its bracket ("[" then a newline)
//     breaks parse_key()'s assumption;
//   - a date-time with no time after its 'T' ("_=0796-05-27T:") breaks
//     parse_time()'s;
//   - a '}' where an array expects a value ("a = [1,}") breaks
//     parse_value()'s;
//   - a non-ASCII character where toml++ asks whether it is whitespace inside
//     a string (right after a backslash, or after a line-ending backslash)
//     is the first case again.
// Such text is never valid TOML (TOML allows non-ASCII only in strings and
// comments), so refusing it first loses nothing. The guard sees strings
// where toml++ does: a quote inside an unquoted value ('_=07&"...') opens
// none, as toml++ reads on through it. The inputs that found these are
// tests/data/toml-crashes/ (two of them from libFuzzer).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace toonface::daemon {

struct TomlHazard {
  int line = 0;    // 1-based
  int column = 0;  // 1-based, in characters
  std::string problem;
};

// The first of: invalid UTF-8 anywhere, a non-ASCII character outside a
// string or comment, a table header without a key, a date's 'T' without a
// time, a bracket closing one of the other kind; nullopt when there is none.
// Any thread; never throws.
std::optional<TomlHazard> find_toml_hazard(std::string_view text);

}  // namespace toonface::daemon
