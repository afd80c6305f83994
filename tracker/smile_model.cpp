#include "tracker/smile_model.hpp"

#include <cmath>

namespace toonface::tracker {

SmileModel::SmileModel(SvmFile file, double logistic_gain, SmileFitInfo fit)
    : file_(std::move(file)), logistic_gain_(logistic_gain), fit_(std::move(fit)) {
  const std::vector<int> labels = file_.svm.labels();
  TOONFACE_CHECK(labels.size() == 2, "smile model must be binary");
  sign_ = labels[0] == 1 ? 1.0 : -1.0;
}

Result<SmileModel> SmileModel::load(const std::string& path) {
  return from_file(
      load_svm_file(path, kSmileModelFormat, kSmileModelVersion, smile_feature_layout()), path);
}

Result<SmileModel> SmileModel::parse(std::string_view text, const std::string& path) {
  return from_file(parse_svm_file_text(text, path, kSmileModelFormat, kSmileModelVersion,
                                       smile_feature_layout()),
                   path);
}

Result<SmileModel> SmileModel::from_file(Result<SvmFile> file, const std::string& path) {
  if (!file) return file.error();
  try {
    const nlohmann::json& m = file->fields;
    SmileFitInfo fit;
    static_cast<SvmFitSummary&>(fit) = read_fit_summary(m);
    fit.held_out_auc = m.at("held_out_auc").get<double>();
    const double gain = m.at("logistic_gain").get<double>();
    if (!(gain > 0)) return Error{path + ": logistic_gain must be > 0"};
    const std::vector<int> labels = file->svm.labels();
    if (labels.size() != 2 || (labels[0] != 0 && labels[0] != 1) || labels[0] + labels[1] != 1) {
      return Error{path + ": the libsvm model must have the two labels 0 and 1"};
    }
    return SmileModel(std::move(file).value(), gain, std::move(fit));
  } catch (const nlohmann::json::exception& e) {
    return Error{path + ": malformed smile model fields (" + e.what() + ")"};
  }
}

Status SmileModel::save(const std::string& path) const {
  SvmFile out = file_;
  out.fields = fit_summary_json(fit_);
  out.fields["held_out_auc"] = fit_.held_out_auc;
  out.fields["logistic_gain"] = logistic_gain_;
  out.fields["score"] = "100 / (1 + exp(-logistic_gain * d)), d = SVM decision value, > 0 smiling";
  return save_svm_file(path, kSmileModelFormat, kSmileModelVersion, out);
}

double SmileModel::decision_value(const std::vector<float>& features) const {
  return sign_ * file_.svm.decision_value(file_.scaling.apply(features));
}

double SmileModel::score(const std::vector<float>& features) const {
  return 100.0 / (1.0 + std::exp(-logistic_gain_ * decision_value(features)));
}

}  // namespace toonface::tracker
