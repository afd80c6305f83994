// A thin owner of one libsvm model: training on dense features, prediction,
// and conversion to/from libsvm's own model text, which the versioned model
// files (smile_model.hpp, emotion_model.hpp) embed.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/result.hpp"

struct svm_model;

namespace toonface::tracker {

enum class SvmKernel { kLinear, kRbf };

struct SvmParams {
  SvmKernel kernel = SvmKernel::kRbf;
  double c = 1;
  double gamma = 0.01;       // RBF only
  bool probability = false;  // train libsvm's pairwise probability model
};

// Immutable once built; predictions are const and safe from several threads.
class SvmModel {
 public:
  // C-SVC on rows of `features` (all of one length) with integer labels.
  // Requires: features.size() == labels.size() >= 2, two or more classes.
  // Blocks for as long as libsvm trains (seconds on a few thousand rows).
  static SvmModel train(const std::vector<std::vector<float>>& features,
                        const std::vector<int>& labels, const SvmParams& params);

  // Parses libsvm's model text (the models train() makes: C-SVC, linear or
  // RBF), every field checked first (tracker/libsvm_text.hpp), with feature
  // indices within 1..feature_count (0: unbounded). `source` names the file
  // in errors: "FILE: the embedded libsvm model: line 5: rho: ...".
  // Never hands unchecked text to libsvm; never throws.
  static Result<SvmModel> from_text(const std::string& text, const std::string& source,
                                    int feature_count = 0);

  // libsvm's model text with feature values rounded to `significant_digits`
  // (libsvm writes 8; 4 keeps standardized features well within their
  // noise and the committed files small).
  std::string to_text(int significant_digits = 4) const;

  // Linear models only: the same decision functions with one support vector
  // per class pair, its weight vector (binary: w = sum of coef_i SV_i), so
  // prediction costs one dot product per pair (6 classes: 15, not one per
  // support vector) and the file holds that many vectors. Probabilities are
  // kept. Requires is_linear() and features 1..dims.
  SvmModel collapsed_linear(int dims) const;
  bool is_linear() const;

  int class_count() const;
  // Class labels in libsvm's internal order (the order of decision values).
  std::vector<int> labels() const;
  int support_vector_count() const;
  bool has_probability() const;

  // Binary models: the decision value, positive for `labels()[0]`.
  double decision_value(std::span<const float> x) const;
  int predict(std::span<const float> x) const;
  // Requires has_probability(). Probabilities in labels() order, sum 1.
  std::vector<double> probabilities(std::span<const float> x) const;

 private:
  struct Storage;
  explicit SvmModel(std::shared_ptr<const Storage> storage) : storage_(std::move(storage)) {}
  const svm_model* raw() const;
  std::shared_ptr<const Storage> storage_;
};

}  // namespace toonface::tracker
