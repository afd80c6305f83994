// Training and evaluation of the smile (GENKI-4K) and emotion (CK+48)
// classifiers. The data readers are shared by the training command, the
// eval command and the tests so that all three see the same split.
#pragma once

#include <string>
#include <vector>

#include "common/result.hpp"
#include "tracker/emotion_model.hpp"
#include "tracker/expression_measures.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/smile_model.hpp"

namespace toonface::tracker {

// One GENKI-4K crop after landmark fitting.
struct GenkiSample {
  int file_number = 0;  // fileNNNN.jpg
  int smiling = 0;      // the label: 1 smiling, 0 not
  // Smallest file number with identical bytes: duplicates share a group and
  // so a side of the split.
  int group = 0;
  bool held_out = false;        // group % 5 == 0, the fixed 20% test split
  int fold = 0;                 // 0..4 for cross-validation on the training part
  double yaw_deg = 0;           // the tracker's estimate (models/pose_geometric.json)
  std::vector<float> features;  // smile_features()
  // smile_features() of the left-right mirrored crop, landmarks fitted anew:
  // training-part samples when asked for (augmentation), else empty.
  std::vector<float> mirrored_features;
};

enum class SplitPart { kAll, kHeldOutOnly };
enum class Mirroring { kNone, kTrainingPart };

// Reads genki_dir (fileNNNN.jpg, labels.txt, carryover_duplicates.txt, whose
// files are dropped), enlarges each 64 px crop to 256 px and fits landmarks
// with find_faces(kGenkiCrop). `every`: use every n-th file only (tests).
// Shows progress on stderr when `progress`. Errors name the file at fault.
// kTrainingPart mirroring fits every training crop twice (twice the time).
Result<std::vector<GenkiSample>> load_genki_samples(const std::string& genki_dir,
                                                    FaceTracker& tracker, SplitPart part,
                                                    int every = 1, bool progress = false,
                                                    Mirroring mirroring = Mirroring::kNone);

// One CK+48 image (contempt is dropped: the emotion rig has no contempt).
struct CkSample {
  std::string file;
  int label = 0;          // index into kEmotionNames
  int subject = 0;        // S### of the file name
  bool held_out = false;  // every 5th subject in sorted order
  int fold = 0;
  std::vector<float> features;  // emotion_features()
};
Result<std::vector<CkSample>> load_ck_samples(const std::string& ck_dir, FaceTracker& tracker,
                                              SplitPart part, bool progress = false);

// Issue 14: how well the avatar's brow and smile channels, as a still gives
// them (find_faces(), the population rest), tell CK+48's expressions apart:
// the brow channel (the two brows' mean raise) surprise against happy,
// sadness, anger, disgust and contempt (fear raises the brows too), the
// smile channel happy against every other class. Each 48 px crop is
// enlarged to 256 px and fitted in the detector's box, or
// in GENKI's framing (StillFraming::kGenkiCrop, as the emotion model's
// trainer does) when no detector finds it. kCropIsTheFace fits every crop as
// the face, its box searched, as `track-image --assume-face` does;
// kGenkiFraming every crop in GENKI's framing (the baseline of the search).
// `every`: every n-th picture of each class (tests). Errors name the file.
enum class CkFit { kDetectorFirst, kCropIsTheFace, kGenkiFraming };
struct CkChannelEvaluation {
  int pictures = 0;
  int fitted_in_detector_box = 0;  // the rest: the crop taken as the face
  double brow_surprise_auc = 0;
  int brow_positives = 0, brow_negatives = 0;
  double smile_happy_auc = 0;
  int smile_positives = 0, smile_negatives = 0;
};
Result<CkChannelEvaluation> evaluate_ck_channels(const std::string& ck_dir, FaceTracker& tracker,
                                                 CkFit fit = CkFit::kDetectorFirst, int every = 1);

// Issue 14: the smile channel on tight crops. Each of `samples`' GENKI-4K
// files (enlarged to 256 px) is cut to the bounds of its landmarks as
// fitted in GENKI's framing (tracker/tight_crops.hpp, margin 1, through
// 64 px as face data sets store them) and scored three ways: taken as the
// face with its box searched (StillFraming::kCropIsTheFace, what
// `track-image --assume-face` does), in GENKI's framing (what it did), and
// by the detectors where they find it; and GENKI's own crops both ways (the
// search must not lose what the fixed framing gets right). `tracker` needs
// the smile model.
struct TightSmileEvaluation {
  int crops = 0;
  double auc_searched = 0, auc_genki_framing = 0;
  int detected = 0;  // the crops the detectors find a face in
  double auc_detected = 0, auc_searched_on_detected = 0;
  double auc_genki_crops_searched = 0, auc_genki_crops_framed = 0;
};
Result<TightSmileEvaluation> evaluate_tight_smile(const std::string& genki_dir,
                                                  FaceTracker& tracker,
                                                  const std::vector<GenkiSample>& samples);

// The population rest NeutralCalibration::population_neutral() holds (a
// still, or a new user's first frames): the medians of raw_measures(), brows
// from the image, over GENKI-4K's non-smiling crops facing the camera
// (|yaw| < 20 deg), enlarged and fitted as load_genki_samples() does, every
// n-th file. Errors name the file.
struct PopulationRest {
  RawMeasures medians;
  int faces = 0;
};
Result<PopulationRest> measure_population_rest(const std::string& genki_dir, FaceTracker& tracker,
                                               int every = 5);

// Area under the ROC curve of `scores` for binary `labels` (ties count 1/2).
double roc_auc(const std::vector<double>& scores, const std::vector<int>& labels);

struct SmileEvaluation {
  int count = 0;
  double accuracy = 0;  // score >= 50 counts as smiling
  double auc = 0;
  struct YawBin {
    double low_deg = 0;
    int count = 0;
    double mean_score = 0;  // of the bin's non-smiling faces
  };
  std::vector<YawBin> neutral_by_yaw;  // 10-degree bins
};
// Requires samples with features.
SmileEvaluation evaluate_smile(const SmileModel& model, const std::vector<GenkiSample>& samples);

struct EmotionEvaluation {
  int count = 0;
  double accuracy = 0;
  std::array<double, kEmotionCount> class_accuracy{};
  std::array<std::array<int, kEmotionCount>, kEmotionCount> confusion{};  // [true][predicted]
  double median_cost_ms = 0;
};
EmotionEvaluation evaluate_emotions(const EmotionModel& model,
                                    const std::vector<CkSample>& samples);

struct TrainingOptions {
  int threads = 2;              // parallel grid-search fits
  std::string pose_model_path;  // for the yaw recorded with GENKI samples
};

// Grid search by 5-fold CV on the training part, refit on it, logistic
// calibration from the out-of-fold decision values, held-out metrics
// measured on the model as written. Shows progress on stderr. Smile: linear
// C-SVC, training crops and their mirror images (a mirrored copy stays in its
// original's fold and is never scored); about 4 minutes on two cores.
// Emotions: linear and RBF; about 2.5 minutes.
Result<SmileFitInfo> train_smile_model(const std::string& genki_dir, const std::string& out_path,
                                       const TrainingOptions& options);
Result<EmotionFitInfo> train_emotion_model(const std::string& ck_dir, const std::string& out_path,
                                           const TrainingOptions& options);

}  // namespace toonface::tracker
