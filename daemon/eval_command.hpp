// `toonface eval` (the tracker's measures, issue 3) and the trainers of the
// tracker's models: `train pdm`, `train boxes`, `train face3d`.
#pragma once

#include <string>
#include <vector>

namespace toonface::daemon {

struct EvalArgs {
  std::string data_dir;       // the shared data folder; empty: default_data_dir()
  std::vector<int> measures;  // empty: all of 1..10
  int afw_every = 1;          // use every n-th AFW face (quick runs)
  std::string config_path;    // the [tracker] settings to measure; empty: the defaults
  std::string per_face_path;  // measures 1-2 face by face as CSV; empty: none
  std::string pose_tsv_path;  // measure 10 frame by frame as TSV; empty: none
};
int run_eval(const EvalArgs& args);

struct TrainPdmArgs {
  std::vector<std::string> data_dirs;  // folders of iBUG .pts files
  std::string out_path;
};
int run_train_pdm(const TrainPdmArgs& args);

struct TrainBoxesArgs {
  std::string data_dir;  // landmarks/afw
  std::string out_path;
};
int run_train_boxes(const TrainBoxesArgs& args);

struct TrainFace3dArgs {
  std::string pdm_path;
  std::string data_dir;  // smile/genki4k
  std::string out_path;
};
int run_train_face3d(const TrainFace3dArgs& args);

}  // namespace toonface::daemon
