// libsvm's model text (what svm_save_model writes), read and checked by us
// rather than by svm_load_model, which trusts its input: a total_sv of 1e9
// or below 0, a missing rho, nr_sv counts that overflow or disagree, or
// another svm_type gave SIGSEGV or an abort. Internal to tracker/.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"

namespace toonface::tracker {

// The models toonface trains: C-SVC, linear or RBF kernel.
struct LibsvmModelText {
  bool rbf = false;  // else linear
  double gamma = 0;  // RBF only
  int class_count = 0;
  std::vector<double> rho;             // one per class pair: k (k - 1) / 2
  std::vector<int> labels;             // class_count, distinct
  std::vector<double> prob_a, prob_b;  // both empty, or one per class pair each
  std::vector<int> per_class;          // support vectors per class; they sum to the total
  // Support vector v: its class_count - 1 coefficients at coef[v * (k - 1) ...],
  // its features (1-based indices, strictly ascending) in [first[v], first[v + 1]).
  std::vector<double> coef;
  std::vector<int> index;
  std::vector<double> value;
  std::vector<std::size_t> first;  // support vectors + 1 entries

  std::size_t support_vector_count() const { return first.empty() ? 0 : first.size() - 1; }
};

// Limits a model must stay within: far beyond the shipped ones (2 and 6
// classes, 1 and 15 support vectors after collapsing, 616 features).
inline constexpr int kMaxSvmClasses = 64;
inline constexpr int kMaxSupportVectors = 1'000'000;

// Every field checked: the keywords (each once, none unknown), svm_type
// c_svc, kernel_type linear or rbf (gamma > 0), nr_class 2..64, total_sv
// 1..1e6 and equal to the sum of nr_sv and to the support vector lines,
// the count of every list, finite numbers, feature indices ascending within
// 1..max_feature_index (0: no upper bound). Errors say which line and what:
// "line 5: rho: 1 number, expected 15". Any thread; never throws.
Result<LibsvmModelText> parse_libsvm_text(std::string_view text, int max_feature_index);

}  // namespace toonface::tracker
