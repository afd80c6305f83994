#include "tracker/emotion_model.hpp"

#include <algorithm>

#include "tracker/expression_features.hpp"

namespace toonface::tracker {

EmotionModel::EmotionModel(SvmFile file, EmotionFitInfo fit)
    : file_(std::move(file)),
      predictor_(file_.svm.is_linear()
                     ? file_.svm.collapsed_linear(feature_count(emotion_feature_layout()))
                     : file_.svm),
      fit_(std::move(fit)) {
  TOONFACE_CHECK(file_.svm.class_count() == kEmotionCount && file_.svm.has_probability(),
                 "emotion model needs six classes and a probability model");
}

Result<EmotionModel> EmotionModel::load(const std::string& path) {
  return from_file(
      load_svm_file(path, kEmotionModelFormat, kEmotionModelVersion, emotion_feature_layout()),
      path);
}

Result<EmotionModel> EmotionModel::parse(std::string_view text, const std::string& path) {
  return from_file(parse_svm_file_text(text, path, kEmotionModelFormat, kEmotionModelVersion,
                                       emotion_feature_layout()),
                   path);
}

Result<EmotionModel> EmotionModel::from_file(Result<SvmFile> file, const std::string& path) {
  if (!file) return file.error();
  if (file->svm.class_count() != kEmotionCount || !file->svm.has_probability()) {
    return Error{path + ": the libsvm model must have " + std::to_string(kEmotionCount) +
                 " classes and a probability model"};
  }
  std::vector<int> labels = file->svm.labels();
  std::sort(labels.begin(), labels.end());
  for (int i = 0; i < kEmotionCount; ++i) {
    if (labels[static_cast<size_t>(i)] != i) return Error{path + ": class labels must be 0..5"};
  }
  try {
    const nlohmann::json& m = file->fields;
    const auto names = m.at("classes").get<std::vector<std::string>>();
    for (int i = 0; i < kEmotionCount; ++i) {
      if (names.size() != kEmotionCount || names[static_cast<size_t>(i)] != kEmotionNames[i])
        return Error{path + ": classes differ from anger, disgust, fear, joy, sadness, surprise"};
    }
    EmotionFitInfo fit;
    static_cast<SvmFitSummary&>(fit) = read_fit_summary(m);
    fit.held_out_class_accuracy = m.at("held_out_class_accuracy").get<std::array<double, 6>>();
    fit.held_out_confusion = m.at("held_out_confusion").get<std::array<std::array<int, 6>, 6>>();
    return EmotionModel(std::move(file).value(), std::move(fit));
  } catch (const nlohmann::json::exception& e) {
    return Error{path + ": malformed emotion model fields (" + e.what() + ")"};
  }
}

Status EmotionModel::save(const std::string& path) const {
  SvmFile out = file_;
  std::vector<std::string> names(kEmotionNames.begin(), kEmotionNames.end());
  out.fields = fit_summary_json(fit_);
  out.fields["classes"] = names;
  out.fields["held_out_class_accuracy"] = fit_.held_out_class_accuracy;
  out.fields["held_out_confusion"] = fit_.held_out_confusion;
  return save_svm_file(path, kEmotionModelFormat, kEmotionModelVersion, out);
}

Emotions EmotionModel::probabilities(const std::vector<float>& features) const {
  const std::vector<double> p = predictor_.probabilities(file_.scaling.apply(features));
  const std::vector<int> labels = predictor_.labels();
  Emotions out;
  for (size_t i = 0; i < p.size(); ++i) out.p[static_cast<size_t>(labels[i])] = p[i];
  return out;
}

int EmotionModel::most_probable(const Emotions& e) {
  return static_cast<int>(std::max_element(e.p.begin(), e.p.end()) - e.p.begin());
}

}  // namespace toonface::tracker
