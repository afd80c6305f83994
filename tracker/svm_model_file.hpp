// The versioned container shared by the smile and emotion model files: a
// JSON document with a format name and version, the feature layout, the
// per-feature standardization and the embedded libsvm model text, plus the
// model's own fields (calibration, recorded metrics). Internal to tracker/.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "tracker/expression_features.hpp"
#include "tracker/svm_model.hpp"

namespace toonface::tracker {

// x' = (x - mean) * inv_std, fitted on the training rows.
struct Standardizer {
  std::vector<float> mean;
  std::vector<float> inv_std;
  static Standardizer fit(const std::vector<std::vector<float>>& rows);
  // Requires x.size() == mean.size().
  std::vector<float> apply(const std::vector<float>& x) const;
};

// What every trained SVM file records about its fit (the models add their
// own figures). The key names below are the files' (format version 1).
struct SvmFitSummary {
  std::string data_description;  // "data"
  std::string kernel;            // "linear" or "rbf"
  double c = 0;
  double gamma = 0;
  int train_count = 0;
  int held_out_count = 0;
  double cv_accuracy = 0;  // on the training part, the chosen parameters
  double held_out_accuracy = 0;
};
// Throws nlohmann::json::exception on a missing or mistyped key (callers
// turn it into an Error naming the file).
SvmFitSummary read_fit_summary(const nlohmann::json& fields);
nlohmann::json fit_summary_json(const SvmFitSummary& fit);

struct SvmFile {
  std::vector<FeatureBlock> layout;
  Standardizer scaling;
  SvmModel svm;
  nlohmann::json fields;  // the model's own keys
};

// Errors name the file and the problem (unreadable, not JSON, wrong format,
// wrong version, a feature layout other than `expected_layout`, bad scaling,
// an embedded libsvm model that does not parse or has the wrong width).
Result<SvmFile> load_svm_file(const std::string& path, const std::string& format, int version,
                              const std::vector<FeatureBlock>& expected_layout);
// The same from the file's text (fuzz/); `path` names it in errors.
Result<SvmFile> parse_svm_file_text(std::string_view text, const std::string& path,
                                    const std::string& format, int version,
                                    const std::vector<FeatureBlock>& expected_layout);

Status save_svm_file(const std::string& path, const std::string& format, int version,
                     const SvmFile& file);

}  // namespace toonface::tracker
