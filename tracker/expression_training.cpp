#include "tracker/expression_training.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "tracker/genki_files.hpp"
#include "tracker/tight_crops.hpp"
#include "tracker/training_progress.hpp"

namespace toonface::tracker {
namespace {

namespace fs = std::filesystem;

// dlib's predictor was trained on faces of ~100-200 px; both data sets are
// far smaller.
constexpr int kWorkSidePx = 256;
constexpr int kHeldOutEvery = 5;
constexpr int kFolds = 5;

cv::Mat decode_gray(const std::string& bytes) {
  return cv::imdecode(
      cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())),
      cv::IMREAD_GRAYSCALE);
}

cv::Mat enlarge(const cv::Mat& gray) {
  cv::Mat work;
  cv::resize(gray, work, cv::Size(kWorkSidePx, kWorkSidePx), 0, 0, cv::INTER_CUBIC);
  return work;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

// Maximum-likelihood a in p = sigmoid(a d) (no offset: 50 stays at d = 0).
double fit_logistic_gain(const std::vector<double>& d, const std::vector<int>& y) {
  double a = 1;
  for (int iter = 0; iter < 50; ++iter) {
    double g = 0, h = 0;
    for (size_t i = 0; i < d.size(); ++i) {
      const double p = sigmoid(a * d[i]);
      g += (p - y[i]) * d[i];
      h += p * (1 - p) * d[i] * d[i];
    }
    if (h < 1e-12) break;
    const double step = g / h;
    a = std::max(a - step, 1e-3);
    if (std::abs(step) < 1e-6) break;
  }
  return a;
}

std::string kernel_name(SvmKernel k) {
  return k == SvmKernel::kLinear ? "linear" : "rbf";
}

// The grid: linear C and RBF (C, gamma = g / feature count).
std::vector<SvmParams> parameter_grid(int dims, const std::vector<double>& linear_c,
                                      const std::vector<double>& rbf_c,
                                      const std::vector<double>& rbf_g) {
  std::vector<SvmParams> grid;
  for (double c : linear_c) grid.push_back({SvmKernel::kLinear, c, 0, false});
  for (double c : rbf_c) {
    for (double g : rbf_g) grid.push_back({SvmKernel::kRbf, c, g / dims, false});
  }
  return grid;
}

struct CvResult {
  SvmParams params;
  double accuracy = 0;
  std::vector<double> decision;  // out-of-fold, binary only, positive = labels()[0]
  std::vector<int> first_label;  // the fold model's labels()[0]
  std::vector<int> predicted;
};

// Every (parameter, fold) fit runs on one of `threads` workers.
// Rows with `copy` set (mirror images) are trained on but never scored, so
// the CV accuracy counts each picture once.
std::vector<CvResult> cross_validate(const std::vector<std::vector<float>>& x,
                                     const std::vector<int>& y, const std::vector<int>& fold,
                                     const std::vector<char>& copy,
                                     const std::vector<SvmParams>& grid, int threads,
                                     const char* what) {
  std::vector<CvResult> results(grid.size());
  for (size_t g = 0; g < grid.size(); ++g) {
    results[g].params = grid[g];
    results[g].decision.assign(x.size(), 0);
    results[g].first_label.assign(x.size(), 0);
    results[g].predicted.assign(x.size(), -1);
  }
  const size_t jobs = grid.size() * kFolds;
  std::atomic<size_t> next{0};
  std::atomic<size_t> done{0};
  ProgressDisplay progress(std::string("train ") + what + ": grid search", jobs);
  auto worker = [&] {
    for (size_t job; (job = next++) < jobs;) {
      const size_t g = job / kFolds;
      const int f = static_cast<int>(job % kFolds);
      std::vector<std::vector<float>> train_x;
      std::vector<int> train_y;
      for (size_t i = 0; i < x.size(); ++i) {
        if (fold[i] != f) train_x.push_back(x[i]), train_y.push_back(y[i]);
      }
      const SvmModel model = SvmModel::train(train_x, train_y, grid[g]);
      const bool binary = model.class_count() == 2;
      const int first = model.labels()[0];
      for (size_t i = 0; i < x.size(); ++i) {
        if (fold[i] != f || copy[i]) continue;
        results[g].predicted[i] = model.predict(x[i]);
        if (binary) results[g].decision[i] = model.decision_value(x[i]);
        results[g].first_label[i] = first;
      }
      char detail[96];
      std::snprintf(detail, sizeof detail, "grid point %zu/%zu (%s C=%g) fold %d/%d", g + 1,
                    grid.size(), kernel_name(grid[g].kernel).c_str(), grid[g].c, f + 1, kFolds);
      progress.update(++done, detail);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(threads, 1); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  progress.finish(std::to_string(jobs) + " fits (" + std::to_string(grid.size()) +
                  " grid points x " + std::to_string(kFolds) + " folds)");
  const auto scored = static_cast<double>(std::count(copy.begin(), copy.end(), 0));
  for (CvResult& r : results) {
    int correct = 0;
    for (size_t i = 0; i < x.size(); ++i) correct += !copy[i] && r.predicted[i] == y[i];
    r.accuracy = static_cast<double>(correct) / scored;
    std::fprintf(stderr, "train %s: %-6s C=%-7g gamma=%-10.3g CV accuracy %.4f\n", what,
                 kernel_name(r.params.kernel).c_str(), r.params.c, r.params.gamma, r.accuracy);
  }
  return results;
}

}  // namespace

Result<std::vector<GenkiSample>> load_genki_samples(const std::string& genki_dir,
                                                    FaceTracker& tracker, SplitPart part, int every,
                                                    bool progress, Mirroring mirroring) {
  const fs::path dir(genki_dir);
  Result<std::vector<GenkiLabel>> read = read_genki_labels((dir / "labels.txt").string());
  if (!read) return read.error();
  std::vector<int> labels;
  for (const GenkiLabel& l : read.value()) labels.push_back(l.smile);
  Result<std::set<std::string>> dropped =
      read_genki_carryovers((dir / "carryover_duplicates.txt").string());
  if (!dropped) return dropped.error();
  // Groups need every file's bytes, even when only some files are used.
  std::map<std::string, int> first_with_bytes;
  std::vector<GenkiSample> samples;
  const int n = static_cast<int>(labels.size());
  std::optional<ProgressDisplay> display;
  if (progress && n > 0) display.emplace("GENKI-4K: fitting landmarks", static_cast<size_t>(n));
  for (int i = 1; i <= n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "file%04d.jpg", i);
    if (display) display->update(static_cast<size_t>(i - 1), name);
    if (dropped->count(name) != 0) continue;
    const std::string path = (dir / name).string();
    const std::string bytes = read_file_bytes(path);
    if (bytes.empty()) return Error{path + ": missing or empty"};
    const int group = first_with_bytes.emplace(bytes, i).first->second;
    const bool held_out = group % kHeldOutEvery == 0;
    if (part == SplitPart::kHeldOutOnly && !held_out) continue;
    if (i % every != 0) continue;
    const cv::Mat gray = decode_gray(bytes);
    if (gray.empty()) return Error{path + ": cannot decode image"};
    const cv::Mat work = enlarge(gray);
    const std::vector<Face> faces = tracker.find_faces(work, StillFraming::kGenkiCrop);
    if (faces.empty()) continue;
    GenkiSample s;
    s.file_number = i;
    s.smiling = labels[static_cast<size_t>(i - 1)];
    s.group = group;
    s.held_out = held_out;
    s.fold = (group / kHeldOutEvery) % kFolds;
    s.yaw_deg = faces.front().pose.yaw_deg;
    s.features = smile_features(work, faces.front().landmarks);
    if (s.features.empty()) continue;
    if (mirroring == Mirroring::kTrainingPart && !held_out) {
      cv::Mat mirrored;
      cv::flip(work, mirrored, 1);
      const std::vector<Face> mirrored_faces =
          tracker.find_faces(mirrored, StillFraming::kGenkiCrop);
      if (!mirrored_faces.empty())
        s.mirrored_features = smile_features(mirrored, mirrored_faces.front().landmarks);
    }
    samples.push_back(std::move(s));
  }
  if (display) display->finish(std::to_string(samples.size()) + " usable pictures");
  return samples;
}

Result<std::vector<CkSample>> load_ck_samples(const std::string& ck_dir, FaceTracker& tracker,
                                              SplitPart part, bool progress) {
  const fs::path dir(ck_dir);
  const std::map<std::string, int> folders = {{"anger", 0}, {"disgust", 1}, {"fear", 2},
                                              {"happy", 3}, {"sadness", 4}, {"surprise", 5}};
  std::vector<CkSample> samples;
  for (const auto& [folder, label] : folders) {
    const fs::path sub = dir / folder;
    std::error_code ec;
    if (!fs::is_directory(sub, ec)) return Error{sub.string() + ": missing CK+48 class folder"};
    for (fs::directory_iterator it(sub, ec), end; it != end; it.increment(ec)) {
      const fs::directory_entry& entry = *it;
      const std::string name = entry.path().filename().string();
      if (entry.path().extension() != ".png") continue;
      int subject = -1;
      if (std::sscanf(name.c_str(), "S%d_", &subject) != 1) {
        return Error{entry.path().string() + ": name does not start with S<subject>_"};
      }
      samples.push_back({entry.path().string(), label, subject, false, 0, {}});
    }
    // An error ends the listing above (the iterator becomes end).
    if (ec) return Error{sub.string() + ": cannot list the folder (" + ec.message() + ")"};
  }
  std::sort(samples.begin(), samples.end(),
            [](const CkSample& a, const CkSample& b) { return a.file < b.file; });
  std::set<int> subjects;
  for (const CkSample& s : samples) subjects.insert(s.subject);
  std::map<int, int> rank;
  for (int s : subjects) rank.emplace(s, static_cast<int>(rank.size()));
  std::vector<CkSample> out;
  std::optional<ProgressDisplay> display;
  if (progress && !samples.empty()) display.emplace("CK+48: fitting landmarks", samples.size());
  size_t seen = 0;
  for (CkSample& s : samples) {
    if (display) display->update(seen, fs::path(s.file).filename().string());
    ++seen;
    const int r = rank.at(s.subject);
    s.held_out = r % kHeldOutEvery == 0;
    s.fold = (r / kHeldOutEvery) % kFolds;
    if (part == SplitPart::kHeldOutOnly && !s.held_out) continue;
    const cv::Mat gray = cv::imread(s.file, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) return Error{s.file + ": cannot decode image"};
    const cv::Mat work = enlarge(gray);
    // CK+48 crops are framed tighter than GENKI's, so the detector's own
    // box is tried first.
    std::vector<Face> faces = tracker.find_faces(work, StillFraming::kFindFaces);
    if (faces.empty()) faces = tracker.find_faces(work, StillFraming::kGenkiCrop);
    if (faces.empty()) continue;
    s.features = emotion_features(work, faces.front().landmarks);
    if (s.features.empty()) continue;
    out.push_back(std::move(s));
  }
  if (display) {
    display->finish(std::to_string(out.size()) + " usable pictures of " +
                    std::to_string(subjects.size()) + " subjects");
  }
  return out;
}

Result<CkChannelEvaluation> evaluate_ck_channels(const std::string& ck_dir, FaceTracker& tracker,
                                                 CkFit fit, int every) {
  const std::vector<std::string> classes = {"anger", "contempt", "disgust", "fear",
                                            "happy", "sadness",  "surprise"};
  CkChannelEvaluation r;
  std::vector<double> brow, smile;
  std::vector<int> surprised, happy;
  for (const std::string& name : classes) {
    const fs::path sub = fs::path(ck_dir) / name;
    std::error_code ec;
    if (!fs::is_directory(sub, ec)) return Error{sub.string() + ": missing CK+48 class folder"};
    std::vector<fs::path> files;
    for (fs::directory_iterator it(sub, ec), end; it != end; it.increment(ec))
      if (it->path().extension() == ".png") files.push_back(it->path());
    if (ec) return Error{sub.string() + ": cannot list the folder (" + ec.message() + ")"};
    std::sort(files.begin(), files.end());
    for (std::size_t i = 0; i < files.size(); i += static_cast<std::size_t>(std::max(1, every))) {
      const cv::Mat gray = cv::imread(files[i].string(), cv::IMREAD_GRAYSCALE);
      if (gray.empty()) return Error{files[i].string() + ": cannot decode image"};
      const cv::Mat work = enlarge(gray);
      std::vector<Face> faces;
      if (fit == CkFit::kDetectorFirst) faces = tracker.find_faces(work, StillFraming::kFindFaces);
      const bool detected = !faces.empty();
      if (!detected)
        faces = tracker.find_faces(work, fit == CkFit::kCropIsTheFace ? StillFraming::kCropIsTheFace
                                                                      : StillFraming::kGenkiCrop);
      if (faces.empty()) continue;
      ++r.pictures;
      r.fitted_in_detector_box += detected;
      const Expression& e = faces.front().expression;
      smile.push_back(e.smile_pct);
      happy.push_back(name == "happy");
      if (name != "fear") {
        brow.push_back(0.5 * (e.brow_raise_left + e.brow_raise_right));
        surprised.push_back(name == "surprise");
      }
    }
  }
  for (int s : surprised) (s ? r.brow_positives : r.brow_negatives)++;
  for (int h : happy) (h ? r.smile_positives : r.smile_negatives)++;
  if (r.brow_positives == 0 || r.brow_negatives == 0 || r.smile_positives == 0)
    return Error{ck_dir + ": too few usable pictures to score the channels"};
  r.brow_surprise_auc = roc_auc(brow, surprised);
  r.smile_happy_auc = roc_auc(smile, happy);
  return r;
}

Result<TightSmileEvaluation> evaluate_tight_smile(const std::string& genki_dir,
                                                  FaceTracker& tracker,
                                                  const std::vector<GenkiSample>& samples) {
  std::vector<double> searched, framed, detected, searched_on_detected, whole_searched,
      whole_framed;
  std::vector<int> labels, labels_detected;
  for (const GenkiSample& s : samples) {
    char name[32];
    std::snprintf(name, sizeof name, "file%04d.jpg", s.file_number);
    const std::string path = (fs::path(genki_dir) / name).string();
    const cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) return Error{path + ": cannot decode image"};
    const cv::Mat work = enlarge(gray);
    const std::vector<Face> reference = tracker.find_faces(work, StillFraming::kGenkiCrop);
    if (reference.empty()) continue;
    whole_framed.push_back(reference.front().expression.smile_pct);
    whole_searched.push_back(
        tracker.find_faces(work, StillFraming::kCropIsTheFace).front().expression.smile_pct);
    const TightCrop crop = make_tight_crop(work, reference.front().landmarks, 1.0, 64, kWorkSidePx);
    const auto smile = [&](StillFraming framing) {
      const std::vector<Face> faces = tracker.find_faces(crop.gray, framing);
      return faces.empty() ? std::optional<double>() : faces.front().expression.smile_pct;
    };
    searched.push_back(*smile(StillFraming::kCropIsTheFace));
    framed.push_back(*smile(StillFraming::kGenkiCrop));
    labels.push_back(s.smiling);
    if (const std::optional<double> d = smile(StillFraming::kFindFaces)) {
      detected.push_back(*d);
      searched_on_detected.push_back(searched.back());
      labels_detected.push_back(s.smiling);
    }
  }
  if (std::count(labels.begin(), labels.end(), 1) == 0 ||
      std::count(labels.begin(), labels.end(), 0) == 0)
    return Error{genki_dir + ": too few usable crops to score tight crops"};
  TightSmileEvaluation r;
  r.crops = static_cast<int>(labels.size());
  r.auc_searched = roc_auc(searched, labels);
  r.auc_genki_framing = roc_auc(framed, labels);
  r.detected = static_cast<int>(labels_detected.size());
  r.auc_detected = roc_auc(detected, labels_detected);
  r.auc_searched_on_detected = roc_auc(searched_on_detected, labels_detected);
  r.auc_genki_crops_searched = roc_auc(whole_searched, labels);
  r.auc_genki_crops_framed = roc_auc(whole_framed, labels);
  return r;
}

Result<PopulationRest> measure_population_rest(const std::string& genki_dir, FaceTracker& tracker,
                                               int every) {
  Result<std::vector<GenkiLabel>> labels =
      read_genki_labels((fs::path(genki_dir) / "labels.txt").string());
  if (!labels) return labels.error();
  std::vector<RawMeasures> rest;
  for (std::size_t i = 1; i <= labels->size(); i += static_cast<std::size_t>(std::max(1, every))) {
    if ((*labels)[i - 1].smile != 0) continue;
    char name[32];
    std::snprintf(name, sizeof name, "file%04zu.jpg", i);
    const std::string file = (fs::path(genki_dir) / name).string();
    const cv::Mat gray = cv::imread(file, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) return Error{file + ": cannot decode image"};
    const cv::Mat work = enlarge(gray);
    const std::vector<Face> faces = tracker.find_faces(work, StillFraming::kGenkiCrop);
    if (faces.empty() || std::abs(faces.front().pose.yaw_deg) >= 20) continue;
    const RawMeasures m = raw_measures(work, faces.front().landmarks, faces.front().pose);
    if (m.valid) rest.push_back(m);
  }
  if (rest.empty()) return Error{genki_dir + ": no usable non-smiling crop"};
  PopulationRest r;
  r.faces = static_cast<int>(rest.size());
  r.medians.valid = true;
  auto med = [&](double RawMeasures::*field) {
    std::vector<double> v;
    for (const RawMeasures& m : rest) v.push_back(m.*field);
    return median(v);
  };
  r.medians.ear_left = med(&RawMeasures::ear_left);
  r.medians.ear_right = med(&RawMeasures::ear_right);
  r.medians.brow_left = med(&RawMeasures::brow_left);
  r.medians.brow_right = med(&RawMeasures::brow_right);
  r.medians.mouth_gap = med(&RawMeasures::mouth_gap);
  r.medians.mouth_width = med(&RawMeasures::mouth_width);
  return r;
}

double roc_auc(const std::vector<double>& scores, const std::vector<int>& labels) {
  std::vector<size_t> order(scores.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] < scores[b]; });
  // Mann-Whitney U with average ranks for ties.
  double rank_sum = 0;
  double positives = 0;
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j < order.size() && scores[order[j]] == scores[order[i]]) ++j;
    const double avg_rank = (static_cast<double>(i + j - 1)) / 2.0 + 1.0;
    for (size_t k = i; k < j; ++k) {
      if (labels[order[k]] == 1) rank_sum += avg_rank, positives += 1;
    }
    i = j;
  }
  const double negatives = static_cast<double>(scores.size()) - positives;
  if (positives == 0 || negatives == 0) return 0.5;
  return (rank_sum - positives * (positives + 1) / 2) / (positives * negatives);
}

SmileEvaluation evaluate_smile(const SmileModel& model, const std::vector<GenkiSample>& samples) {
  SmileEvaluation e;
  std::vector<double> scores;
  std::vector<int> labels;
  std::map<int, std::pair<int, double>> bins;
  int correct = 0;
  for (const GenkiSample& s : samples) {
    const double score = model.score(s.features);
    scores.push_back(score);
    labels.push_back(s.smiling);
    correct += (score >= 50) == (s.smiling == 1);
    if (s.smiling == 0) {
      auto& bin = bins[static_cast<int>(std::floor(s.yaw_deg / 10.0))];
      bin.first += 1;
      bin.second += score;
    }
  }
  e.count = static_cast<int>(samples.size());
  e.accuracy = e.count > 0 ? static_cast<double>(correct) / e.count : 0;
  e.auc = roc_auc(scores, labels);
  for (const auto& [bin, stats] : bins)
    e.neutral_by_yaw.push_back({bin * 10.0, stats.first, stats.second / stats.first});
  return e;
}

EmotionEvaluation evaluate_emotions(const EmotionModel& model,
                                    const std::vector<CkSample>& samples) {
  EmotionEvaluation e;
  std::array<int, kEmotionCount> totals{};
  int correct = 0;
  std::vector<double> costs;
  for (const CkSample& s : samples) {
    const auto start = std::chrono::steady_clock::now();
    const int predicted = EmotionModel::most_probable(model.probabilities(s.features));
    costs.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    e.confusion[static_cast<size_t>(s.label)][static_cast<size_t>(predicted)] += 1;
    totals[static_cast<size_t>(s.label)] += 1;
    correct += predicted == s.label;
  }
  e.count = static_cast<int>(samples.size());
  e.accuracy = e.count > 0 ? static_cast<double>(correct) / e.count : 0;
  for (size_t c = 0; c < kEmotionCount; ++c)
    e.class_accuracy[c] = totals[c] > 0 ? static_cast<double>(e.confusion[c][c]) / totals[c] : 0;
  e.median_cost_ms = median(costs);
  return e;
}

Result<SmileFitInfo> train_smile_model(const std::string& genki_dir, const std::string& out_path,
                                       const TrainingOptions& options) {
  TrackerSettings settings;
  settings.pose_model_path = options.pose_model_path;
  Result<std::unique_ptr<FaceTracker>> tracker = FaceTracker::create(settings);
  if (!tracker) return tracker.error();
  Result<std::vector<GenkiSample>> samples =
      load_genki_samples(genki_dir, **tracker, SplitPart::kAll, 1, true, Mirroring::kTrainingPart);
  if (!samples) return samples.error();
  std::vector<std::vector<float>> raw_train;
  std::vector<int> y, fold;
  std::vector<char> copy;
  std::vector<GenkiSample> held_out;
  for (GenkiSample& s : *samples) {
    if (s.held_out) {
      held_out.push_back(s);
      continue;
    }
    raw_train.push_back(s.features);
    y.push_back(s.smiling);
    fold.push_back(s.fold);
    copy.push_back(0);
    // A smile is left-right symmetric: the mirror image doubles the training
    // data (CV 0.9130 against 0.9117 without, linear C=0.0003 / 0.001).
    if (!s.mirrored_features.empty()) {
      raw_train.push_back(s.mirrored_features);
      y.push_back(s.smiling);
      fold.push_back(s.fold);
      copy.push_back(1);
    }
  }
  const auto originals = static_cast<size_t>(std::count(copy.begin(), copy.end(), 0));
  if (raw_train.size() < 100 || held_out.empty())
    return Error{genki_dir + ": too few usable pictures (" + std::to_string(raw_train.size()) +
                 ")"};
  const Standardizer scaling = Standardizer::fit(raw_train);
  std::vector<std::vector<float>> x;
  for (const auto& r : raw_train) x.push_back(scaling.apply(r));
  const int dims = static_cast<int>(x.front().size());
  std::fprintf(stderr,
               "train smile: %zu training pictures + %zu mirror images, %zu held out, %d "
               "features\n",
               originals, x.size() - originals, held_out.size(), dims);

  // Linear C around the optimum, and one RBF point (the best of a wider RBF
  // sweep: CV 0.910-0.912 on the raw or PCA-reduced features) so the kernel
  // is chosen by the same cross-validation; RBF models need hundreds of
  // support vectors, megabytes on file.
  const std::vector<CvResult> cv = cross_validate(
      x, y, fold, copy, parameter_grid(dims, {0.0001, 0.0003, 0.001, 0.003}, {4}, {1}),
      options.threads, "smile");
  const CvResult& top = *std::max_element(
      cv.begin(), cv.end(),
      [](const CvResult& a, const CvResult& b) { return a.accuracy < b.accuracy; });
  // A linear model within half a point of the best costs one dot product per
  // frame instead of ~1000 kernel evaluations and its file is one vector.
  const CvResult* chosen = &top;
  for (const CvResult& r : cv) {
    if (r.params.kernel == SvmKernel::kLinear && r.accuracy >= top.accuracy - 0.005 &&
        (chosen->params.kernel != SvmKernel::kLinear || r.accuracy > chosen->accuracy))
      chosen = &r;
  }
  const CvResult& best = *chosen;
  // Out-of-fold decision values of the pictures, oriented so positive = smiling.
  std::vector<double> oof;
  std::vector<int> oof_y;
  for (size_t i = 0; i < x.size(); ++i) {
    if (copy[i]) continue;
    oof.push_back(best.first_label[i] == 1 ? best.decision[i] : -best.decision[i]);
    oof_y.push_back(y[i]);
  }
  const double gain = fit_logistic_gain(oof, oof_y);

  std::fprintf(stderr,
               "train smile: refitting %s C=%g gamma=%g on all %zu training rows (with mirror "
               "images)\n",
               kernel_name(best.params.kernel).c_str(), best.params.c, best.params.gamma, x.size());
  SmileFitInfo fit;
  fit.kernel = kernel_name(best.params.kernel);
  fit.c = best.params.c;
  fit.gamma = best.params.gamma;
  fit.train_count = static_cast<int>(originals);
  fit.held_out_count = static_cast<int>(held_out.size());
  fit.cv_accuracy = best.accuracy;
  std::ostringstream description;
  description << "GENKI-4K: " << samples->size()
              << " usable crops (carry-over duplicates dropped), enlarged to 256 px, dlib "
                 "landmarks in the mapped crop box; held out: duplicate groups whose first file "
                 "number is a multiple of 5; CV folds: (group / 5) % 5; trained on the "
              << originals << " training crops and " << x.size() - originals
              << " mirror images of them (landmarks fitted anew)";
  fit.data_description = description.str();
  const SvmModel svm = best.params.kernel == SvmKernel::kLinear
                           ? SvmModel::train(x, y, best.params).collapsed_linear(dims)
                           : SvmModel::train(x, y, best.params);
  {
    SmileModel trained(SvmFile{smile_feature_layout(), scaling, svm, {}}, gain, fit);
    if (Status saved = trained.save(out_path); !saved) return saved.error();
  }
  // Metrics of the model as written (support vectors rounded), then stored.
  Result<SmileModel> written = SmileModel::load(out_path);
  if (!written) return written.error();
  const SmileEvaluation eval = evaluate_smile(*written, held_out);
  fit.held_out_accuracy = eval.accuracy;
  fit.held_out_auc = eval.auc;
  SmileModel final_model(SvmFile{smile_feature_layout(), scaling, svm, {}}, gain, fit);
  if (Status saved = final_model.save(out_path); !saved) return saved.error();
  std::fprintf(stderr,
               "train smile: %d support vectors, logistic gain %.3f; held-out accuracy %.4f, "
               "AUC %.4f (%d pictures); wrote %s\n",
               final_model.support_vector_count(), gain, eval.accuracy, eval.auc, eval.count,
               out_path.c_str());
  return fit;
}

Result<EmotionFitInfo> train_emotion_model(const std::string& ck_dir, const std::string& out_path,
                                           const TrainingOptions& options) {
  TrackerSettings settings;
  settings.pose_model_path = options.pose_model_path;
  Result<std::unique_ptr<FaceTracker>> tracker = FaceTracker::create(settings);
  if (!tracker) return tracker.error();
  Result<std::vector<CkSample>> samples = load_ck_samples(ck_dir, **tracker, SplitPart::kAll, true);
  if (!samples) return samples.error();
  std::vector<std::vector<float>> raw_train;
  std::vector<int> y, fold;
  std::vector<CkSample> held_out;
  std::set<int> train_subjects, held_subjects;
  for (CkSample& s : *samples) {
    if (s.held_out) {
      held_subjects.insert(s.subject);
      held_out.push_back(s);
      continue;
    }
    train_subjects.insert(s.subject);
    raw_train.push_back(s.features);
    y.push_back(s.label);
    fold.push_back(s.fold);
  }
  if (raw_train.size() < 60 || held_out.empty())
    return Error{ck_dir + ": too few usable pictures (" + std::to_string(raw_train.size()) + ")"};
  const Standardizer scaling = Standardizer::fit(raw_train);
  std::vector<std::vector<float>> x;
  for (const auto& r : raw_train) x.push_back(scaling.apply(r));
  const int dims = static_cast<int>(x.front().size());
  std::fprintf(stderr,
               "train emotions: %zu training pictures (%zu subjects), %zu held out (%zu "
               "subjects), %d features\n",
               x.size(), train_subjects.size(), held_out.size(), held_subjects.size(), dims);
  const std::vector<CvResult> cv = cross_validate(x, y, fold, std::vector<char>(x.size(), 0),
                                                  parameter_grid(dims, {0.001, 0.01}, {1, 10}, {1}),
                                                  options.threads, "emotions");
  const CvResult& best = *std::max_element(
      cv.begin(), cv.end(),
      [](const CvResult& a, const CvResult& b) { return a.accuracy < b.accuracy; });
  SvmParams params = best.params;
  params.probability = true;
  EmotionFitInfo fit;
  fit.kernel = kernel_name(params.kernel);
  fit.c = params.c;
  fit.gamma = params.gamma;
  fit.train_count = static_cast<int>(x.size());
  fit.held_out_count = static_cast<int>(held_out.size());
  fit.cv_accuracy = best.accuracy;
  std::ostringstream description;
  description << "CK+48 without contempt: " << samples->size() << " usable crops of "
              << train_subjects.size() + held_subjects.size()
              << " subjects, enlarged to 256 px, dlib landmarks (detector box, else the mapped "
                 "crop box); held out: every 5th subject (S###) in sorted order; CV folds by "
                 "subject";
  fit.data_description = description.str();
  std::fprintf(stderr, "train emotions: refitting %s C=%g gamma=%g with probabilities\n",
               fit.kernel.c_str(), fit.c, fit.gamma);
  const SvmModel svm = SvmModel::train(x, y, params);
  {
    EmotionModel trained(SvmFile{emotion_feature_layout(), scaling, svm, {}}, fit);
    if (Status saved = trained.save(out_path); !saved) return saved.error();
  }
  Result<EmotionModel> written = EmotionModel::load(out_path);
  if (!written) return written.error();
  const EmotionEvaluation eval = evaluate_emotions(*written, held_out);
  fit.held_out_accuracy = eval.accuracy;
  fit.held_out_class_accuracy = eval.class_accuracy;
  fit.held_out_confusion = eval.confusion;
  EmotionModel final_model(SvmFile{emotion_feature_layout(), scaling, svm, {}}, fit);
  if (Status saved = final_model.save(out_path); !saved) return saved.error();
  std::fprintf(stderr, "train emotions: held-out accuracy %.4f (%d pictures); wrote %s\n",
               eval.accuracy, eval.count, out_path.c_str());
  return fit;
}

}  // namespace toonface::tracker
