// The libsvm text inside the smile and emotion model files, read by our own
// checked parser (tracker/libsvm_text.hpp): damaged text is one error naming
// the file, never libsvm's SIGSEGV or abort, and good text predicts exactly
// as libsvm's own loader does.
#include <gtest/gtest.h>
#include <libsvm/svm.h>
#include <sys/stat.h>

#include <cctype>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>

#include "tests/support/data_dir.hpp"
#include "tests/support/process.hpp"
#include "tracker/emotion_model.hpp"
#include "tracker/expression_features.hpp"
#include "tracker/smile_model.hpp"
#include "tracker/svm_model.hpp"

namespace toonface::tracker {
namespace {

namespace fs = std::filesystem;

const std::string kValid =
    "svm_type c_svc\nkernel_type rbf\ngamma 0.5\nnr_class 2\ntotal_sv 2\nrho 0.1\nlabel 1 0\n"
    "nr_sv 1 1\nSV\n0.5 1:0.1 2:0.2 \n-0.5 1:0.3 3:0.1 \n";

// kValid with the line starting with `key` replaced (or dropped, when
// `line` is empty).
std::string with_line(const std::string& key, const std::string& line) {
  std::istringstream in(kValid);
  std::string out;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind(key, 0) != 0)
      out += l + "\n";
    else if (!line.empty())
      out += line + "\n";
  }
  return out;
}

TEST(SvmText, ValidTextLoads) {
  auto model = SvmModel::from_text(kValid, "m.json", 3);
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->class_count(), 2);
  EXPECT_EQ(model->support_vector_count(), 2);
  EXPECT_EQ(model->labels(), (std::vector<int>{1, 0}));
  EXPECT_FALSE(model->has_probability());
}

struct Damage {
  const char* what;
  std::string text;
  std::string problem;  // the message after "m.json: the embedded libsvm model: "
};

void PrintTo(const Damage& d, std::ostream* os) {
  *os << d.what;
}

class DamagedSvmText : public ::testing::TestWithParam<Damage> {};

TEST_P(DamagedSvmText, IsOneErrorNamingTheFile) {
  const Damage& d = GetParam();
  auto model = SvmModel::from_text(d.text, "m.json", 3);
  ASSERT_FALSE(model.ok()) << d.what;
  EXPECT_EQ(model.error().message, "m.json: the embedded libsvm model: " + d.problem) << d.what;
}

// The first four gave SIGSEGV or an abort inside svm_load_model or the
// first prediction.
INSTANTIATE_TEST_SUITE_P(
    EachKind, DamagedSvmText,
    ::testing::Values(
        Damage{"total_sv 1e9", with_line("total_sv", "total_sv 1000000000"),
               "line 5: total_sv: 1000000000, expected 1..1000000"},
        Damage{"negative total_sv", with_line("total_sv", "total_sv -2"),
               "line 5: total_sv: -2, expected 1..1000000"},
        Damage{"no rho", with_line("rho", ""), "no 'rho' line"},
        // 2147483647 + 2147483647 + 4 wraps to 2 in an int.
        Damage{"nr_sv that overflows to total_sv",
               "svm_type c_svc\nkernel_type linear\nnr_class 3\ntotal_sv 2\nrho 0 0 0\n"
               "label 0 1 2\nnr_sv 2147483647 2147483647 4\nSV\n1 0 1:1\n1 0 1:1\n",
               "line 7: nr_sv: the counts add up to 4294967298, total_sv is 2"},
        Damage{"nu_svr", with_line("svm_type", "svm_type nu_svr"),
               "line 1: svm_type: only c_svc is supported (the models toonface trains)"},
        Damage{"one_class", with_line("svm_type", "svm_type one_class"),
               "line 1: svm_type: only c_svc is supported (the models toonface trains)"},
        Damage{"epsilon_svr", with_line("svm_type", "svm_type epsilon_svr"),
               "line 1: svm_type: only c_svc is supported (the models toonface trains)"},
        Damage{"precomputed kernel", with_line("kernel_type", "kernel_type precomputed"),
               "line 2: kernel_type: only linear and rbf are supported"},
        Damage{"no gamma for rbf", with_line("gamma", ""),
               "no 'gamma' line (needed by the rbf kernel)"},
        Damage{"gamma not positive", with_line("gamma", "gamma -1"),
               "line 3: gamma: expected one number > 0"},
        Damage{"one class", with_line("nr_class", "nr_class 1"),
               "line 4: nr_class: 1, expected 2..64"},
        Damage{"nr_class beyond int", with_line("nr_class", "nr_class 4294967298"),
               "line 4: nr_class: '4294967298' is not an integer"},
        Damage{"rho of another class count", with_line("rho", "rho 0.1 0.2"),
               "line 6: rho: 2 values, expected 1"},
        Damage{"rho not a number", with_line("rho", "rho nan"),
               "line 6: rho: 'nan' is not a number"},
        Damage{"labels not distinct", with_line("label", "label 1 1"),
               "line 7: label: the labels are not distinct"},
        Damage{"probA without probB", with_line("label", "label 1 0\nprobA 0.1"),
               "probA and probB come together"},
        Damage{"negative nr_sv", with_line("nr_sv", "nr_sv 3 -1"),
               "line 8: nr_sv: a negative count"},
        Damage{"a keyword twice", with_line("label", "label 1 0\nrho 0.2"),
               "line 8: rho: given twice"},
        Damage{"an unknown keyword", with_line("label", "label 1 0\nwobble 1"),
               "line 8: unknown keyword 'wobble'"},
        Damage{"no SV section", "svm_type c_svc\n",
               "no 'SV' line: the model has no support vectors"},
        Damage{"empty", "", "no 'SV' line: the model has no support vectors"},
        Damage{"fewer vectors than total_sv", kValid.substr(0, kValid.rfind("-0.5")),
               "1 support vectors, total_sv is 2"},
        Damage{"more vectors than total_sv", kValid + "0.1 1:1\n",
               "line 12: more support vectors than total_sv = 2"},
        Damage{"indices not ascending", with_line("-0.5", "-0.5 3:0.3 1:0.1"),
               "line 11: feature index 1 is not above the one before it (indices start at 1 "
               "and ascend)"},
        Damage{"index 0", with_line("-0.5", "-0.5 0:0.3"),
               "line 11: feature index 0 is not above the one before it (indices start at 1 "
               "and ascend)"},
        Damage{"index beyond the features", with_line("-0.5", "-0.5 4:0.3"),
               "line 11: feature index 4, the model has 3 features"},
        Damage{"a value that is not finite", with_line("-0.5", "-0.5 1:inf"),
               "line 11: '1:inf' is not INDEX:VALUE"},
        Damage{"a coefficient missing", with_line("-0.5", "1:0.3"),
               "line 11: coefficient '1:0.3' is not a number"},
        Damage{"garbage coefficient", with_line("-0.5", "x 1:1"),
               "line 11: coefficient 'x' is not a number"}),
    // The test's name says the damage: "DamagedSvmText/.../total_sv_1e9".
    [](const ::testing::TestParamInfo<Damage>& info) {
      std::string name;
      for (const char* c = info.param.what; *c != '\0'; ++c)
        name += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
      return name + "_" + std::to_string(info.index);
    });

// Our parser builds the same model libsvm's loader does, for the shipped
// files (the text is libsvm's own, written by svm_save_model).
TEST(SvmText, ShippedModelsPredictAsLibsvmsOwnLoaderDoes) {
  for (const char* name : {"smile_svm.json", "emotion_svm.json"}) {
    std::ifstream in(testing::source_dir() / "models" / name);
    const auto doc = nlohmann::json::parse(in);
    const std::string text = doc.at("libsvm_model").get<std::string>();
    int dims = 0;
    for (const auto& block : doc.at("features")) dims += block.at("count").get<int>();
    auto ours = SvmModel::from_text(text, name, dims);
    ASSERT_TRUE(ours.ok()) << ours.error().message;

    const testing::TempDir dir;
    const fs::path file = dir / "model.txt";
    std::ofstream(file) << text;
    svm_model* theirs = svm_load_model(file.c_str());
    ASSERT_NE(theirs, nullptr);
    EXPECT_EQ(ours->class_count(), svm_get_nr_class(theirs));
    EXPECT_EQ(ours->support_vector_count(), svm_get_nr_sv(theirs));
    std::mt19937 rng(7);
    std::normal_distribution<float> value(0.0f, 1.0f);
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<float> x(static_cast<std::size_t>(dims));
      for (float& v : x) v = value(rng);
      std::vector<svm_node> nodes;
      for (int i = 0; i < dims; ++i) nodes.push_back({i + 1, x[static_cast<std::size_t>(i)]});
      nodes.push_back({-1, 0});
      EXPECT_EQ(ours->predict(x), static_cast<int>(svm_predict(theirs, nodes.data())));
      if (ours->class_count() == 2) {
        double decision = 0;
        svm_predict_values(theirs, nodes.data(), &decision);
        EXPECT_DOUBLE_EQ(ours->decision_value(x), decision);
      }
      if (ours->has_probability()) {
        std::vector<double> p(static_cast<std::size_t>(ours->class_count()));
        svm_predict_probability(theirs, nodes.data(), p.data());
        const auto mine = ours->probabilities(x);
        for (std::size_t c = 0; c < p.size(); ++c) EXPECT_DOUBLE_EQ(mine[c], p[c]);
      }
    }
    svm_free_and_destroy_model(&theirs);
  }
}

// The shipped smile model with its libsvm text damaged, or the whole file
// nested 100000 deep, or a FIFO: one error naming the file, through the
// loader every model uses.
TEST(SvmModelFile, DamagedFilesAreOneErrorNamingThem) {
  std::ifstream in(testing::source_dir() / "models/smile_svm.json");
  const auto good = nlohmann::json::parse(in);
  const testing::TempDir dir;
  auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = dir / name;
    std::ofstream(path) << text;
    return path;
  };
  nlohmann::json huge_total = good;
  std::string text = good.at("libsvm_model").get<std::string>();
  huge_total["libsvm_model"] =
      std::regex_replace(text, std::regex("total_sv \\d+"), "total_sv 1000000000");
  nlohmann::json no_rho = good;
  no_rho["libsvm_model"] = std::regex_replace(text, std::regex("rho [^\n]*\n"), "");
  const std::string fifo = dir / "fifo.json";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  for (const auto& [path, problem] : std::vector<std::pair<std::string, std::string>>{
           {write("huge.json", huge_total.dump()),
            "the embedded libsvm model: line 4: total_sv: 1000000000, expected 1..1000000"},
           {write("norho.json", no_rho.dump()), "the embedded libsvm model: no 'rho' line"},
           {write("deep.json", std::string(100000, '[') + std::string(100000, ']')),
            "JSON nested deeper than 64 levels"},
           {fifo, "the model file is a FIFO, not a regular file"},
           {"/dev/zero", "the model file is a character device, not a regular file"}}) {
    auto model = SmileModel::load(path);
    ASSERT_FALSE(model.ok()) << path;
    EXPECT_EQ(model.error().message, path + ": " + problem);
  }
}

// The loaders the fuzzers call take the file's text: the same model as
// from the file, and the same error naming what they were told.
TEST(SvmModelFile, ParsesFromTextAsFromTheFile) {
  const fs::path path = testing::source_dir() / "models/smile_svm.json";
  const std::string text = testing::read_file(path);
  auto from_text = SmileModel::parse(text, "smile.json");
  auto from_file = SmileModel::load(path.string());
  ASSERT_TRUE(from_text.ok()) << from_text.error().message;
  ASSERT_TRUE(from_file.ok()) << from_file.error().message;
  const auto features =
      std::vector<float>(static_cast<std::size_t>(feature_count(smile_feature_layout())), 0.25f);
  EXPECT_EQ(from_text->decision_value(features), from_file->decision_value(features));
  auto bad = EmotionModel::parse("{\"format\": 3}", "emotion.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message.rfind("emotion.json: format 3", 0), 0u) << bad.error().message;
}

}  // namespace
}  // namespace toonface::tracker
