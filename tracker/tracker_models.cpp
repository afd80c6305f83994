#include "tracker/tracker_models.hpp"

#include "tracker/pose_model.hpp"

namespace toonface::tracker {

Result<std::shared_ptr<const TrackerModels>> load_tracker_models(const TrackerSettings& settings) {
  PoseMapping mapping;
  if (!settings.pose_model_path.empty()) {
    Result<PoseModel> model = load_pose_model(settings.pose_model_path);
    if (!model) return model.error();
    mapping = model->mapping;
  }
  std::optional<PointDistributionModel> pdm;
  if (!settings.pdm_path.empty()) {
    Result<PointDistributionModel> loaded = load_pdm(settings.pdm_path);
    if (!loaded) return loaded.error();
    pdm = std::move(loaded).value();
  }
  std::optional<FaceModel3d> face3d;
  if (!settings.face3d_path.empty()) {
    Result<FaceModel3d> loaded = load_face_model_3d(settings.face3d_path);
    if (!loaded) return loaded.error();
    face3d = std::move(loaded).value();
  }
  Result<LandmarkFitter> fitter = LandmarkFitter::load(settings.shape_model_path);
  if (!fitter) return fitter.error();
  std::optional<ExpressionEstimator> expression;
  if (!settings.smile_model_path.empty()) {
    Result<ExpressionEstimator> loaded = ExpressionEstimator::load(
        ExpressionModelPaths{settings.smile_model_path, settings.emotion_model_path});
    if (!loaded) return loaded.error();
    expression = std::move(loaded).value();
  }
  return std::shared_ptr<const TrackerModels>(new TrackerModels{std::move(fitter).value(), mapping,
                                                                std::move(pdm), std::move(face3d),
                                                                std::move(expression)});
}

}  // namespace toonface::tracker
