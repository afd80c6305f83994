// `toonface train smile`, `toonface train emotions` and
// `toonface eval-expression` (issue 4). Exit codes as in commands.hpp.
#pragma once

#include <string>
#include <vector>

namespace toonface::daemon {

struct TrainExpressionArgs {
  std::string data_dir;  // GENKI-4K (smile) or CK+48 (emotions)
  std::string out_path;
  int threads = 2;
};
int run_train_smile(const TrainExpressionArgs& args);
int run_train_emotions(const TrainExpressionArgs& args);

// Prints the committed models' held-out figures (recomputed), the smile
// score's drift with yaw, the expression stage's per-frame cost and the
// blink detector's result on the webcam clips.
struct EvalExpressionArgs {
  std::string data_dir;    // the shared data folder; empty: default_data_dir()
  std::string models_dir;  // default: default_models_dir()
  // Only these parts (kEvalExpressionParts); empty: all of them.
  std::vector<std::string> only;
};
inline const std::vector<std::string> kEvalExpressionParts = {
    "smile", "costs", "blinks", "rest", "channels", "tight", "emotions"};
int run_eval_expression(const EvalExpressionArgs& args);

}  // namespace toonface::daemon
