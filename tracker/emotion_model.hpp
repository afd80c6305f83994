// The basic-emotion classifier: a multi-class libsvm C-SVC with libsvm's
// probability model on emotion_features(), trained on CK+48 by
// expression_training.hpp. File: "toonface-emotion-svm" version 1.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "tracker/face.hpp"
#include "tracker/svm_model_file.hpp"

namespace toonface::tracker {

inline constexpr const char* kEmotionModelFormat = "toonface-emotion-svm";
inline constexpr int kEmotionModelVersion = 1;

// Class i of the model is kEmotionNames[i] (CK+'s "happy" is joy; CK+'s
// contempt is not modelled).
inline constexpr std::array<const char*, kEmotionCount> kEmotionNames = {
    "anger", "disgust", "fear", "joy", "sadness", "surprise"};

struct EmotionFitInfo : SvmFitSummary {  // cv_accuracy: folds by subject
  std::array<double, kEmotionCount> held_out_class_accuracy{};
  // confusion[true][predicted], held-out image counts.
  std::array<std::array<int, kEmotionCount>, kEmotionCount> held_out_confusion{};
};

class EmotionModel {
 public:
  EmotionModel(SvmFile file, EmotionFitInfo fit);
  static Result<EmotionModel> load(const std::string& path);
  // The same from the file's text (fuzz/); `path` names it in errors.
  static Result<EmotionModel> parse(std::string_view text, const std::string& path);
  Status save(const std::string& path) const;

  // `features` from emotion_features(). Probabilities sum to 1. Thread-safe.
  Emotions probabilities(const std::vector<float>& features) const;
  // The most probable class index (0..kEmotionCount-1).
  static int most_probable(const Emotions& e);

  const EmotionFitInfo& fit() const { return fit_; }

 private:
  static Result<EmotionModel> from_file(Result<SvmFile> file, const std::string& path);

  SvmFile file_;  // as loaded or trained, what save() writes
  // What predicts: file_'s model, collapsed to one weight vector per class
  // pair when linear (SvmModel::collapsed_linear; 339 support vectors became
  // 15 in the shipped model, the same probabilities at a twentieth of the
  // cost).
  SvmModel predictor_;
  EmotionFitInfo fit_;
};

}  // namespace toonface::tracker
