// The versioned container shared by the smile and emotion model files: a
// JSON document with a format name and version, the feature layout, the
// per-feature standardization and the embedded libsvm model text, plus the
// model's own fields (calibration, recorded metrics). Internal to tracker/.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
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

Status save_svm_file(const std::string& path, const std::string& format, int version,
                     const SvmFile& file);

}  // namespace toonface::tracker
