#include <cstdio>

#include "daemon/commands.hpp"
#include "daemon/config.hpp"
#include "daemon/expression_commands.hpp"
#include "daemon/logging.hpp"
#include "tracker/expression_training.hpp"

namespace toonface::daemon {
namespace {

tracker::TrainingOptions options(const TrainExpressionArgs& args) {
  tracker::TrainingOptions o;
  o.threads = args.threads;
  o.pose_model_path = default_config().tracker.pose_model_path;
  return o;
}

}  // namespace

int run_train_smile(const TrainExpressionArgs& args) {
  const auto trained = tracker::train_smile_model(args.data_dir, args.out_path, options(args));
  if (!trained.ok()) {
    print_error(trained.error().message);
    return kExitFailure;
  }
  return kExitOk;
}

int run_train_emotions(const TrainExpressionArgs& args) {
  const auto trained = tracker::train_emotion_model(args.data_dir, args.out_path, options(args));
  if (!trained.ok()) {
    print_error(trained.error().message);
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace toonface::daemon
