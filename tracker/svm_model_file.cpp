#include "tracker/svm_model_file.hpp"

#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

namespace toonface::tracker {

Standardizer Standardizer::fit(const std::vector<std::vector<float>>& rows) {
  TOONFACE_CHECK(!rows.empty(), "Standardizer::fit needs rows");
  const size_t dims = rows.front().size();
  std::vector<double> sum(dims, 0), sum2(dims, 0);
  for (const auto& r : rows) {
    for (size_t i = 0; i < dims; ++i) sum[i] += r[i], sum2[i] += double(r[i]) * r[i];
  }
  Standardizer s;
  const double n = static_cast<double>(rows.size());
  for (size_t i = 0; i < dims; ++i) {
    const double m = sum[i] / n;
    const double var = std::max(sum2[i] / n - m * m, 0.0);
    s.mean.push_back(static_cast<float>(m));
    // A constant feature carries nothing; scale 0 keeps it at 0.
    s.inv_std.push_back(var > 1e-12 ? static_cast<float>(1.0 / std::sqrt(var)) : 0.0f);
  }
  return s;
}

std::vector<float> Standardizer::apply(const std::vector<float>& x) const {
  TOONFACE_CHECK(x.size() == mean.size(), "Standardizer::apply: wrong feature count");
  std::vector<float> out(x.size());
  for (size_t i = 0; i < x.size(); ++i) out[i] = (x[i] - mean[i]) * inv_std[i];
  return out;
}

Result<SvmFile> load_svm_file(const std::string& path, const std::string& format, int version,
                              const std::vector<FeatureBlock>& expected_layout) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open model file"};
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return parse_svm_file_text(text, path, format, version, expected_layout);
}

Result<SvmFile> parse_svm_file_text(std::string_view text, const std::string& path,
                                    const std::string& format, int version,
                                    const std::vector<FeatureBlock>& expected_layout) {
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return Error{path + ": not a JSON model file"};
  try {
    if (!doc.contains("format") || doc["format"] != format) {
      return Error{path + ": format " +
                   (doc.contains("format") ? doc["format"].dump() : "missing") + ", expected \"" +
                   format + "\""};
    }
    const int found_version = doc.value("version", -1);
    if (found_version != version) {
      return Error{path + ": wrong format version " + std::to_string(found_version) +
                   ", expected " + std::to_string(version)};
    }
    std::vector<FeatureBlock> layout;
    for (const auto& b : doc.at("features")) {
      layout.push_back({b.at("name").get<std::string>(), b.at("count").get<int>()});
    }
    const int expected = feature_count(expected_layout);
    if (feature_count(layout) != expected) {
      return Error{path + ": " + std::to_string(feature_count(layout)) + " features, expected " +
                   std::to_string(expected) + " (model from another feature version)"};
    }
    for (size_t i = 0; i < layout.size() && i < expected_layout.size(); ++i) {
      if (layout[i].name != expected_layout[i].name ||
          layout[i].count != expected_layout[i].count || layout.size() != expected_layout.size()) {
        return Error{path + ": feature block '" + layout[i].name +
                     "' differs from the code's, expected '" + expected_layout[i].name + "'"};
      }
    }
    Standardizer scaling;
    scaling.mean = doc.at("scaling").at("mean").get<std::vector<float>>();
    scaling.inv_std = doc.at("scaling").at("inv_std").get<std::vector<float>>();
    if (static_cast<int>(scaling.mean.size()) != expected ||
        static_cast<int>(scaling.inv_std.size()) != expected) {
      return Error{path + ": scaling has " + std::to_string(scaling.mean.size()) + "/" +
                   std::to_string(scaling.inv_std.size()) + " entries, expected " +
                   std::to_string(expected)};
    }
    Result<SvmModel> svm = SvmModel::from_text(doc.at("libsvm_model").get<std::string>(), path);
    if (!svm) return svm.error();
    return SvmFile{std::move(layout), std::move(scaling), std::move(svm).value(), doc.at("model")};
  } catch (const nlohmann::json::exception& e) {
    return Error{path + ": malformed model file (" + e.what() + ")"};
  }
}

Status save_svm_file(const std::string& path, const std::string& format, int version,
                     const SvmFile& file) {
  nlohmann::json features = nlohmann::json::array();
  for (const FeatureBlock& b : file.layout)
    features.push_back({{"name", b.name}, {"count", b.count}});
  nlohmann::json doc = {
      {"format", format},
      {"version", version},
      {"features", features},
      {"model", file.fields},
      {"scaling", {{"mean", file.scaling.mean}, {"inv_std", file.scaling.inv_std}}},
      {"libsvm_model", file.svm.to_text()},
  };
  std::ofstream out(path);
  if (!out) return Error{path + ": cannot write model file"};
  out << doc.dump(1) << '\n';
  if (!out) return Error{path + ": write failed"};
  return {};
}

SvmFitSummary read_fit_summary(const nlohmann::json& m) {
  SvmFitSummary fit;
  fit.data_description = m.at("data").get<std::string>();
  fit.kernel = m.at("kernel").get<std::string>();
  fit.c = m.at("c").get<double>();
  fit.gamma = m.at("gamma").get<double>();
  fit.train_count = m.at("train_count").get<int>();
  fit.held_out_count = m.at("held_out_count").get<int>();
  fit.cv_accuracy = m.at("cv_accuracy").get<double>();
  fit.held_out_accuracy = m.at("held_out_accuracy").get<double>();
  return fit;
}

nlohmann::json fit_summary_json(const SvmFitSummary& fit) {
  return {
      {"data", fit.data_description},
      {"kernel", fit.kernel},
      {"c", fit.c},
      {"gamma", fit.gamma},
      {"train_count", fit.train_count},
      {"held_out_count", fit.held_out_count},
      {"cv_accuracy", fit.cv_accuracy},
      {"held_out_accuracy", fit.held_out_accuracy},
  };
}

}  // namespace toonface::tracker
