// The trainers' progress display: the line's content, and the two output
// modes (redrawn in place on a terminal, plain lines in a log).
#include "tracker/training_progress.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace toonface::tracker {
namespace {

std::string contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string text;
  for (int c; (c = std::fgetc(f)) != EOF;) text += static_cast<char>(c);
  return text;
}

size_t count_of(const std::string& text, char c) {
  return static_cast<size_t>(std::count(text.begin(), text.end(), c));
}

TEST(ProgressText, ShowsBarStepPercentAndEta) {
  // 10 of 40 steps took 30 s: 30 more steps at 3 s each.
  const std::string text = progress_text("train smile", 10, 40, "fold 3/5", 30.0, 8);
  EXPECT_EQ(text, "train smile: [##......] 10/40  25%  fold 3/5  ETA 1m30s");
}

TEST(ProgressText, LeavesOutTheEtaBeforeTheFirstStepAndTheBarInLogs) {
  EXPECT_EQ(progress_text("x", 0, 3, "", 0.0, 0), "x: 0/3   0%");
  EXPECT_EQ(progress_text("x", 3, 3, "", 75.0, 4), "x: [####] 3/3 100%  in 1m15s");
}

TEST(FormatDuration, PicksUnitsByMagnitude) {
  EXPECT_EQ(format_duration(44.6), "45s");
  EXPECT_EQ(format_duration(185), "3m05s");
  EXPECT_EQ(format_duration(3720), "1h02m");
  EXPECT_EQ(format_duration(-3), "0s");
}

TEST(ProgressDisplay, PlainModeWritesAboutTenLinesAndNoCarriageReturn) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressDisplay progress("train test", 100, f, false);
    for (size_t i = 1; i <= 100; ++i) progress.update(i, "step");
    progress.finish("done");
  }
  const std::string text = contents(f);
  std::fclose(f);
  EXPECT_EQ(count_of(text, '\r'), 0u) << text;
  EXPECT_EQ(count_of(text, '\n'), 11u) << text;  // one per tenth + the summary
  EXPECT_NE(text.find("train test: 50/100  50%"), std::string::npos) << text;
  EXPECT_NE(text.find("train test: done\n"), std::string::npos) << text;
}

TEST(ProgressDisplay, TerminalModeRedrawsOneLineInPlace) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressDisplay progress("train test", 4, f, true);
    progress.update(1, "a");
    progress.update(4, "d");
    progress.update(2, "late worker");  // out of order: ignored
    progress.finish("done");
  }
  const std::string text = contents(f);
  std::fclose(f);
  EXPECT_EQ(count_of(text, '\n'), 1u) << text;  // only the summary ends the line
  EXPECT_GE(count_of(text, '\r'), 2u) << text;
  EXPECT_NE(text.find("4/4 100%"), std::string::npos) << text;
  EXPECT_EQ(text.find("late worker"), std::string::npos) << text;
  // The summary clears the rest of the redrawn line ("\033[K") and ends it.
  EXPECT_TRUE(text.ends_with(": done\033[K\n")) << text;
}

TEST(ProgressDisplay, AnUnfinishedTerminalLineIsEndedOnDestruction) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  { ProgressDisplay("train test", 4, f, true).update(1, ""); }
  const std::string text = contents(f);
  std::fclose(f);
  EXPECT_EQ(text.back(), '\n') << text;
}

}  // namespace
}  // namespace toonface::tracker
