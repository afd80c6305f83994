#include "tracker/svm_model.hpp"

#include <libsvm/svm.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdio>
#include <mutex>
#include <sstream>

#include "common/check.hpp"
#include "tracker/libsvm_text.hpp"

namespace toonface::tracker {

struct SvmModel::Storage {
  // What prediction reads: `trained`, or `parsed`.
  const svm_model* model = nullptr;
  // From svm_train (libsvm's allocations); its support vectors point into
  // the training nodes.
  svm_model* trained = nullptr;
  std::vector<svm_node> training_nodes;
  // Built by from_text from checked text, pointing into the vectors below
  // (never svm_load_model, which trusts what it reads).
  svm_model parsed{};
  std::vector<svm_node> nodes;
  std::vector<svm_node*> vectors;
  std::vector<std::vector<double>> coef;
  std::vector<double*> coef_rows;
  LibsvmModelText text;

  Storage() = default;
  Storage(const Storage&) = delete;
  Storage& operator=(const Storage&) = delete;
  ~Storage() {
    if (trained != nullptr) svm_free_and_destroy_model(&trained);
  }
};

namespace {

void quiet(const char*) {}

void silence_libsvm() {
  static std::once_flag once;
  std::call_once(once, [] { svm_set_print_string_function(&quiet); });
}

std::vector<svm_node> dense_nodes(std::span<const float> x) {
  std::vector<svm_node> nodes(x.size() + 1);
  for (size_t i = 0; i < x.size(); ++i) {
    nodes[i].index = static_cast<int>(i) + 1;
    nodes[i].value = x[i];
  }
  nodes[x.size()].index = -1;
  return nodes;
}

// libsvm reads and writes models only by path; an anonymous in-memory file
// avoids temporary files in shared folders.
class MemoryFile {
 public:
  MemoryFile() : fd_(memfd_create("toonface-svm", 0)) {}
  ~MemoryFile() {
    if (fd_ >= 0) close(fd_);
  }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  bool ok() const { return fd_ >= 0; }
  std::string path() const { return "/proc/self/fd/" + std::to_string(fd_); }
  bool write_all(const std::string& text) const {
    size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
      if (n <= 0) return false;
      done += static_cast<size_t>(n);
    }
    return true;
  }
  std::string read_all() const {
    std::string text;
    char buffer[1 << 16];
    ::lseek(fd_, 0, SEEK_SET);
    for (ssize_t n; (n = ::read(fd_, buffer, sizeof buffer)) > 0;)
      text.append(buffer, static_cast<size_t>(n));
    return text;
  }

 private:
  int fd_;
};

std::string round_support_vectors(const std::string& text, int digits, int coef_count) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  bool in_vectors = false;
  while (std::getline(in, line)) {
    if (!in_vectors) {
      out << line << '\n';
      in_vectors = line == "SV";
      continue;
    }
    std::istringstream tokens(line);
    std::string token;
    for (int i = 0; i < coef_count && tokens >> token; ++i) out << token << ' ';
    while (tokens >> token) {
      const size_t colon = token.find(':');
      char value[32];
      std::snprintf(value, sizeof value, "%.*g", digits, std::stod(token.substr(colon + 1)));
      out << token.substr(0, colon) << ':' << value << ' ';
    }
    out << '\n';
  }
  return out.str();
}

}  // namespace

SvmModel SvmModel::train(const std::vector<std::vector<float>>& features,
                         const std::vector<int>& labels, const SvmParams& params) {
  TOONFACE_CHECK(features.size() == labels.size() && features.size() >= 2,
                 "SvmModel::train needs one label per row and at least two rows");
  silence_libsvm();
  const size_t dims = features.front().size();
  auto storage = std::make_shared<Storage>();
  storage->training_nodes.resize(features.size() * (dims + 1));
  std::vector<svm_node*> rows(features.size());
  std::vector<double> y(features.size());
  for (size_t r = 0; r < features.size(); ++r) {
    TOONFACE_CHECK(features[r].size() == dims, "SvmModel::train: rows differ in length");
    svm_node* row = &storage->training_nodes[r * (dims + 1)];
    for (size_t i = 0; i < dims; ++i) row[i] = {static_cast<int>(i) + 1, features[r][i]};
    row[dims].index = -1;
    rows[r] = row;
    y[r] = labels[r];
  }
  svm_problem problem{};
  problem.l = static_cast<int>(features.size());
  problem.y = y.data();
  problem.x = rows.data();
  svm_parameter p{};
  p.svm_type = C_SVC;
  p.kernel_type = params.kernel == SvmKernel::kLinear ? LINEAR : RBF;
  p.gamma = params.gamma;
  p.C = params.c;
  p.cache_size = 200;
  p.eps = 1e-3;
  p.shrinking = 1;
  p.probability = params.probability ? 1 : 0;
  const char* invalid = svm_check_parameter(&problem, &p);
  TOONFACE_CHECK(invalid == nullptr, std::string("libsvm parameters: ") + (invalid ? invalid : ""));
  storage->trained = svm_train(&problem, &p);
  storage->model = storage->trained;
  // svm_train copies the parameters but keeps pointers into the nodes only.
  return SvmModel(std::move(storage));
}

Result<SvmModel> SvmModel::from_text(const std::string& text, const std::string& source,
                                     int feature_count) {
  Result<LibsvmModelText> parsed = parse_libsvm_text(text, feature_count);
  if (!parsed.ok()) return Error{source + ": the embedded libsvm model: " + parsed.error().message};
  auto storage = std::make_shared<Storage>();
  storage->text = std::move(parsed).value();
  const LibsvmModelText& t = storage->text;
  const std::size_t count = t.support_vector_count();
  const std::size_t k = static_cast<std::size_t>(t.class_count);
  // Each support vector's features, then index -1 (libsvm's end mark).
  storage->nodes.reserve(t.index.size() + count);
  std::vector<std::size_t> starts;
  for (std::size_t v = 0; v < count; ++v) {
    starts.push_back(storage->nodes.size());
    for (std::size_t i = t.first[v]; i < t.first[v + 1]; ++i)
      storage->nodes.push_back({t.index[i], t.value[i]});
    storage->nodes.push_back({-1, 0});
  }
  for (std::size_t start : starts) storage->vectors.push_back(&storage->nodes[start]);
  storage->coef.assign(k - 1, std::vector<double>(count));
  for (std::size_t v = 0; v < count; ++v)
    for (std::size_t c = 0; c + 1 < k; ++c) storage->coef[c][v] = t.coef[v * (k - 1) + c];
  for (auto& row : storage->coef) storage->coef_rows.push_back(row.data());

  svm_model& m = storage->parsed;
  m.param.svm_type = C_SVC;
  m.param.kernel_type = t.rbf ? RBF : LINEAR;
  m.param.gamma = t.gamma;
  m.nr_class = t.class_count;
  m.l = static_cast<int>(count);
  m.SV = storage->vectors.data();
  m.sv_coef = storage->coef_rows.data();
  // libsvm's prediction only reads through these pointers.
  m.rho = const_cast<double*>(t.rho.data());
  m.label = const_cast<int*>(t.labels.data());
  m.nSV = const_cast<int*>(t.per_class.data());
  m.probA = t.prob_a.empty() ? nullptr : const_cast<double*>(t.prob_a.data());
  m.probB = t.prob_b.empty() ? nullptr : const_cast<double*>(t.prob_b.data());
  m.sv_indices = nullptr;
  m.free_sv = 0;
  storage->model = &m;
  return SvmModel(std::move(storage));
}

std::string SvmModel::to_text(int significant_digits) const {
  MemoryFile file;
  TOONFACE_CHECK(file.ok(), "memfd_create failed");
  TOONFACE_CHECK(svm_save_model(file.path().c_str(), raw()) == 0, "svm_save_model failed");
  return round_support_vectors(file.read_all(), significant_digits, class_count() - 1);
}

SvmModel SvmModel::collapsed_linear(int dims) const {
  const svm_model* m = raw();
  TOONFACE_CHECK(m->param.kernel_type == LINEAR && m->param.svm_type == C_SVC,
                 "collapsed_linear needs a linear C-SVC model");
  const int k = m->nr_class;
  std::vector<int> start(static_cast<size_t>(k), 0);
  for (int c = 1; c < k; ++c) start[c] = start[c - 1] + m->nSV[c - 1];
  // One-vs-one: pair (i, j)'s decision value is w_ij . x - rho_ij with
  // w_ij = sum over class i's vectors of coef[j - 1] SV + over class j's of
  // coef[i] SV. Each w_ij becomes one support vector of class i whose only
  // nonzero coefficient is pair (i, j)'s, so libsvm's own prediction (and
  // its pairwise probability coupling) gives the same values.
  auto add = [&](std::vector<double>& w, int vector, int coef_row) {
    for (const svm_node* n = m->SV[vector]; n->index != -1; ++n) {
      if (n->index >= 1 && n->index <= dims)
        w[static_cast<size_t>(n->index - 1)] += m->sv_coef[coef_row][vector] * n->value;
    }
  };
  std::ostringstream vectors;
  vectors.precision(17);
  std::vector<int> per_class(static_cast<size_t>(k), 0);
  int total = 0;
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j) {
      std::vector<double> w(static_cast<size_t>(dims), 0.0);
      for (int v = start[i]; v < start[i] + m->nSV[i]; ++v) add(w, v, j - 1);
      for (int v = start[j]; v < start[j] + m->nSV[j]; ++v) add(w, v, i);
      for (int c = 0; c < k - 1; ++c) vectors << (c == j - 1 ? 1 : 0) << ' ';
      for (int d = 0; d < dims; ++d) vectors << d + 1 << ':' << w[static_cast<size_t>(d)] << ' ';
      vectors << '\n';
      ++per_class[static_cast<size_t>(i)];
      ++total;
    }
  }
  const int pairs = k * (k - 1) / 2;
  std::ostringstream text;
  text.precision(17);
  text << "svm_type c_svc\nkernel_type linear\nnr_class " << k << "\ntotal_sv " << total << "\nrho";
  for (int p = 0; p < pairs; ++p) text << ' ' << m->rho[p];
  text << "\nlabel";
  for (int c = 0; c < k; ++c) text << ' ' << m->label[c];
  if (m->probA != nullptr && m->probB != nullptr) {
    text << "\nprobA";
    for (int p = 0; p < pairs; ++p) text << ' ' << m->probA[p];
    text << "\nprobB";
    for (int p = 0; p < pairs; ++p) text << ' ' << m->probB[p];
  }
  text << "\nnr_sv";
  for (int c = 0; c < k; ++c) text << ' ' << per_class[static_cast<size_t>(c)];
  text << "\nSV\n" << vectors.str();
  Result<SvmModel> collapsed = from_text(text.str(), "collapsed linear model", dims);
  TOONFACE_CHECK(collapsed.ok(), "collapsed linear model does not parse");
  return std::move(collapsed).value();
}

bool SvmModel::is_linear() const {
  return raw()->param.kernel_type == LINEAR;
}

const svm_model* SvmModel::raw() const {
  return storage_->model;
}

int SvmModel::class_count() const {
  return svm_get_nr_class(raw());
}

std::vector<int> SvmModel::labels() const {
  std::vector<int> out(static_cast<size_t>(class_count()));
  svm_get_labels(raw(), out.data());
  return out;
}

int SvmModel::support_vector_count() const {
  return svm_get_nr_sv(raw());
}

bool SvmModel::has_probability() const {
  return svm_check_probability_model(raw()) != 0;
}

double SvmModel::decision_value(std::span<const float> x) const {
  TOONFACE_CHECK(class_count() == 2, "decision_value needs a binary model");
  const std::vector<svm_node> nodes = dense_nodes(x);
  double value = 0;
  svm_predict_values(raw(), nodes.data(), &value);
  return value;
}

int SvmModel::predict(std::span<const float> x) const {
  const std::vector<svm_node> nodes = dense_nodes(x);
  return static_cast<int>(svm_predict(raw(), nodes.data()));
}

std::vector<double> SvmModel::probabilities(std::span<const float> x) const {
  TOONFACE_CHECK(has_probability(), "probabilities() on a model without a probability model");
  const std::vector<svm_node> nodes = dense_nodes(x);
  std::vector<double> out(static_cast<size_t>(class_count()));
  svm_predict_probability(raw(), nodes.data(), out.data());
  return out;
}

}  // namespace toonface::tracker
