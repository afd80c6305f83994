// The smile classifier: a libsvm C-SVC on smile_features(), trained on
// GENKI-4K by smile_training.hpp, with its decision value mapped to the
// seed paper's 0 (neutral) .. 100 (laugh) scale by a logistic whose 50 is
// the SVM's decision boundary. File: "toonface-smile-svm" version 1.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "tracker/svm_model_file.hpp"

namespace toonface::tracker {

inline constexpr const char* kSmileModelFormat = "toonface-smile-svm";
inline constexpr int kSmileModelVersion = 1;

// What the trainer measured, stored in the file so a test can check that the
// committed model still reproduces it.
struct SmileFitInfo : SvmFitSummary {  // cv_accuracy: 5-fold
  double held_out_auc = 0;
};

class SmileModel {
 public:
  // logistic_gain > 0: score = 100 / (1 + exp(-gain * d)), d > 0 for smiles.
  SmileModel(SvmFile file, double logistic_gain, SmileFitInfo fit);

  // Errors name the file: unreadable, wrong format/version, feature layout or
  // count differing from smile_feature_layout(), malformed fields.
  static Result<SmileModel> load(const std::string& path);
  // The same from the file's text (fuzz/); `path` names it in errors.
  static Result<SmileModel> parse(std::string_view text, const std::string& path);
  Status save(const std::string& path) const;

  // `features` from smile_features(). Positive: smiling. Thread-safe.
  double decision_value(const std::vector<float>& features) const;
  // 0..100, 50 at the decision boundary, increasing with decision_value.
  double score(const std::vector<float>& features) const;

  const SmileFitInfo& fit() const { return fit_; }
  double logistic_gain() const { return logistic_gain_; }
  int support_vector_count() const { return file_.svm.support_vector_count(); }

 private:
  static Result<SmileModel> from_file(Result<SvmFile> file, const std::string& path);

  SvmFile file_;
  double logistic_gain_;
  SmileFitInfo fit_;
  double sign_;  // +1 when libsvm's first label is "smiling" (1)
};

}  // namespace toonface::tracker
