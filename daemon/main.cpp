// toonface: a webcam in, a cartoon avatar out.
#include <CLI/CLI.hpp>

#include "daemon/commands.hpp"
#include "daemon/eval_command.hpp"
#include "daemon/expression_commands.hpp"
#include "daemon/logging.hpp"
#include "daemon/portrait_command.hpp"
#include "daemon/signals.hpp"
#include "daemon/vdfes_command.hpp"
#include "daemon/version.hpp"

namespace td = toonface::daemon;

namespace {

// CLI11 validator for "WxH" with even sides within the encoders' limits.
struct SizeValidator : CLI::Validator {
  SizeValidator() {
    name_ = "WxH";
    func_ = [](const std::string& text) -> std::string {
      const auto size = td::parse_size(text);
      if (!size) return "expected WIDTHxHEIGHT, e.g. 640x480";
      if (size->width_px < 16 || size->width_px > 1920 || size->height_px < 16 ||
          size->height_px > 1080)
        return "size must be within 16x16..1920x1080";
      return {};
    };
  }
};

}  // namespace

int main(int argc, char** argv) {
  // Before any thread exists, so every thread inherits the mask and only
  // the signal watcher sees these signals.
  td::block_control_signals();

  CLI::App app{"toonface: turns a webcam into a live cartoon avatar"};
  app.set_version_flag("--version", td::version());
  app.require_subcommand(1);
  app.footer(
      "Environment: TOONFACE_MODELS, the model folder (default: the source tree's models/, else "
      "the installed share/toonface/models); TOONFACE_DATA, the shared data folder of eval and "
      "eval-expression (default: ../shared/data beside the source tree). Exit codes: 0 done, 1 a "
      "runtime failure, 2 a usage or config error, 130/143 stopped by SIGINT/SIGTERM (run: 0).");
  const SizeValidator size_validator;

  td::RunArgs run;
  auto* run_cmd = app.add_subcommand("run", "Run the daemon in the foreground (systemd runs this)");
  run_cmd->add_option("--config", run.config_path, "Config file")
      ->default_val(TOONFACE_DEFAULT_CONFIG);
  run_cmd->add_option("--track-log", run.track_log_path,
                      "Also write the tracking JSON of every analysed camera frame to this file, "
                      "one line each (default: none)");
  run_cmd->add_flag("--preview", run.preview,
                    "Show the avatar in a window (skipped, with a warning, without a display)");

  td::ReplayArgs replay;
  std::string replay_size;  // empty: the config's
  auto* replay_cmd = app.add_subcommand("replay", "Run the pipeline on a recorded video");
  replay_cmd->add_option("input", replay.input, "Video file")->required();
  replay_cmd
      ->add_option("--output,-o", replay.outputs,
                   "Output URL: out.mp4, out.mkv, rtp://HOST:PORT, v4l2:/dev/videoN")
      ->required();
  replay_cmd->add_option("--sdp", replay.sdp_path,
                         "SDP file to write for the rtp:// output (required with one)");
  replay_cmd->add_flag("--realtime", replay.realtime,
                       "Pace the input at the file's own rate (default: as fast as possible)");
  replay_cmd
      ->add_option("--fps", replay.fps,
                   "Output frame rate (default: --config's output.fps, else 30)")
      ->check(CLI::Range(1, 120))
      ->default_str("30");
  replay_cmd
      ->add_option("--size", replay_size,
                   "Output size WxH (default: --config's output.width x height, else 640x480)")
      ->check(size_validator)
      ->default_str("640x480");
  replay_cmd->add_option("--config", replay.config_path,
                         "Settings from a config file: all but [input] and output.targets/sdp "
                         "(the clip, --output and --sdp replace them)");
  replay_cmd->add_option("--params-log", replay.params_log_path,
                         "Write the rig parameters of each rendered frame, one JSON line each "
                         "(default: none)");
  replay_cmd->add_flag("--preview", replay.preview,
                       "Show the avatar in a window (skipped, with a warning, without a display)");

  td::TrackImageArgs track_image;
  auto* track_image_cmd =
      app.add_subcommand("track-image", "Track faces in still images, one JSON line per image");
  track_image_cmd
      ->add_option("images", track_image.images,
                   "Image files (one that cannot be read: an error line, the others still "
                   "tracked, exit 1)")
      ->required();
  track_image_cmd->add_flag("--assume-face", track_image.assume_face,
                            "The image is one face, cut however tight (its box is searched)");
  track_image_cmd->add_option("--config", track_image.config_path,
                              "Tracker settings ([tracker], [log]) from a config file");

  td::TrackVideoArgs track_video;
  auto* track_video_cmd =
      app.add_subcommand("track-video", "Track a face through a video, one JSON line per frame");
  track_video_cmd->add_option("input", track_video.input, "Video file")->required();
  track_video_cmd->add_option("--config", track_video.config_path,
                              "Tracker settings ([tracker], [log]) from a config file");

  td::RenderArgs render;
  std::string render_size = "640x480";
  auto* render_cmd = app.add_subcommand("render", "Render one avatar frame to a PNG");
  render_cmd->add_option("--param,-p", render.params,
                         "NAME=VALUE, repeatable (docs/rig-format.md; angles in degrees; a value "
                         "outside what the rig draws is refused)");
  auto* render_out = render_cmd->add_option(
      "--out", render.out_path, "Output image (.png; the format follows the extension)");
  render_cmd
      ->add_option("--sheet", render.sheet_path,
                   "Write a contact sheet PNG (poses and expressions; cells of --size)")
      ->excludes(render_out);
  render_cmd->add_option("--rig", render.rig, "Rig name (kid, cat) or rig file path")
      ->capture_default_str();
  render_cmd->add_option("--size", render_size, "Size WxH")
      ->check(size_validator)
      ->capture_default_str();

  td::BenchArgs bench;
  auto* bench_cmd =
      app.add_subcommand("bench", "Per-stage and end-to-end timings on a recorded video");
  bench_cmd->add_option("input", bench.input, "Video file")->required();
  bench_cmd
      ->add_option("--cores", bench.cores,
                   "Measure on this many cores only; 0: on 1 core, then on 2 (each in a child "
                   "process)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();

  auto* train_cmd = app.add_subcommand("train", "Fit a model from data");
  train_cmd->require_subcommand(1);
  td::TrainPoseArgs train_pose;
  auto* train_pose_cmd =
      train_cmd->add_subcommand("pose", "Fit the geometric pose mapping on GENKI-4K and clips");
  train_pose_cmd->add_option("--data", train_pose.data_dir, "GENKI-4K folder")->required();
  train_pose_cmd->add_option("--video", train_pose.video_dir,
                             "Folder of the webcam and ytf clips with CLM references");
  train_pose_cmd->add_option("--out", train_pose.out_path, "Model file to write")->required();
  td::TrainExpressionArgs train_smile, train_emotions;
  auto* train_smile_cmd = train_cmd->add_subcommand(
      "smile", "Train the smile SVM on GENKI-4K (grid search, 5-fold CV)");
  train_smile_cmd->add_option("--data", train_smile.data_dir, "GENKI-4K folder")->required();
  train_smile_cmd->add_option("--out", train_smile.out_path, "Model file to write")->required();
  train_smile_cmd->add_option("--threads", train_smile.threads, "Parallel fits")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  auto* train_emotions_cmd =
      train_cmd->add_subcommand("emotions", "Train the basic-emotion SVM on CK+48");
  train_emotions_cmd->add_option("--data", train_emotions.data_dir, "CK+48 folder")->required();
  train_emotions_cmd->add_option("--out", train_emotions.out_path, "Model file to write")
      ->required();
  train_emotions_cmd->add_option("--threads", train_emotions.threads, "Parallel fits")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();

  td::TrainPdmArgs train_pdm;
  auto* train_pdm_cmd = train_cmd->add_subcommand(
      "pdm", "Build the point distribution model from iBUG .pts annotations");
  train_pdm_cmd->add_option("--data", train_pdm.data_dirs, "Folders of .pts files")->required();
  train_pdm_cmd->add_option("--out", train_pdm.out_path, "Model file to write")->required();
  td::TrainBoxesArgs train_boxes;
  auto* train_boxes_cmd = train_cmd->add_subcommand(
      "boxes", "Fit the cascade-box -> dlib-box mapping on annotated stills");
  train_boxes_cmd->add_option("--data", train_boxes.data_dir, "Folder of images + .pts")
      ->required();
  train_boxes_cmd->add_option("--out", train_boxes.out_path, "Mapping file to write")->required();
  td::TrainFace3dArgs train_face3d;
  auto* train_face3d_cmd = train_cmd->add_subcommand(
      "face3d", "Derive the 3D mean face for PnP pose from the PDM and GENKI-4K");
  train_face3d_cmd->add_option("--pdm", train_face3d.pdm_path, "PDM file")->required();
  train_face3d_cmd->add_option("--data", train_face3d.data_dir, "GENKI-4K folder")->required();
  train_face3d_cmd->add_option("--out", train_face3d.out_path, "Model file to write")->required();

  td::PortraitArgs portrait;
  auto* portrait_cmd = app.add_subcommand(
      "portrait", "Make a personalized cartoon portrait (a rig file) from a photo or a clip");
  portrait_cmd->add_option("input", portrait.input, "A photo, or a clip (its best frontal frames)");
  portrait_cmd->add_option("--out", portrait.out_path, "The rig file to write (.json)");
  portrait_cmd->add_option("--sheet", portrait.sheet_path,
                           "Also a PNG: the photo beside the portrait's poses");
  portrait_cmd->add_option("--report", portrait.report_path,
                           "Also a JSON report: descriptors, distances, colours");
  portrait_cmd->add_option("--set", portrait.sets,
                           "CLASS=VARIANT or KEY_colour=#rrggbb (repeatable)");
  portrait_cmd->add_flag("--list", portrait.list,
                         "List the organ library's classes, variants and colours");
  portrait_cmd->add_option("--config", portrait.config_path,
                           "Config file (its [tracker] settings)");

  td::EvalPortraitArgs eval_portrait;
  auto* eval_portrait_cmd = app.add_subcommand(
      "eval-portrait", "Print the portrait's measures: same person, same portrait; cost");
  eval_portrait_cmd->add_option(
      "--data", eval_portrait.data_dir,
      "The shared data folder (default: $TOONFACE_DATA, else ../shared/data beside the checkout)");
  eval_portrait_cmd->add_option("--config", eval_portrait.config_path,
                                "Config file (its [tracker] settings)");

  auto* vdfes_cmd = app.add_subcommand("vdfes", "The premium rig's builder (docs/vdfes.md)");
  vdfes_cmd->require_subcommand(1);
  td::VdfesSketchesArgs vdfes_sketches;
  auto* vdfes_sketches_cmd = vdfes_cmd->add_subcommand(
      "sketches", "Read and check a character's template and sketches; print what each set draws");
  vdfes_sketches_cmd
      ->add_option("FOLDER", vdfes_sketches.folder,
                   "The character's folder (template.json and its sets' SVGs)")
      ->required();

  td::VdfesCheckArgs vdfes_check;
  auto* vdfes_check_cmd = vdfes_cmd->add_subcommand(
      "check", "Build the character's base model and print its fidelity measures (JSON)");
  vdfes_check_cmd->add_option("FOLDER", vdfes_check.folder, "The character's folder")->required();
  td::VdfesBuildArgs vdfes_build;
  auto* vdfes_build_cmd = vdfes_cmd->add_subcommand(
      "build", "Build the character's premium model file (byte-identical for the same sources)");
  vdfes_build_cmd->add_option("FOLDER", vdfes_build.folder, "The character's folder")->required();
  vdfes_build_cmd->add_option("-o,--output", vdfes_build.output,
                              "The model file (default: NAME.vdfes beside the folder)");

  td::TrainPortraitStatsArgs train_portrait_stats;
  auto* train_portrait_stats_cmd = train_cmd->add_subcommand(
      "portrait-stats",
      "Measure how real faces' organ descriptors spread (the portrait's match model)");
  train_portrait_stats_cmd
      ->add_option("--data", train_portrait_stats.data_dirs, "Folders of .pts files")
      ->required();
  train_portrait_stats_cmd
      ->add_option("--out", train_portrait_stats.out_path, "Model file to write")
      ->required();

  // An installed binary has no checkout to default to (daemon/config.hpp).
  const char* const kEvalDataHelp =
      "The shared data folder (default: $TOONFACE_DATA, else ../shared/data beside the "
      "checkout when run from its build tree)";
  td::EvalExpressionArgs eval_expression;
  auto* eval_expression_cmd = app.add_subcommand(
      "eval-expression", "Print the smile, emotion and blink figures of the committed models");
  eval_expression_cmd->add_option("--data", eval_expression.data_dir, kEvalDataHelp);
  eval_expression_cmd->add_option("--models", eval_expression.models_dir,
                                  "Model folder (default: $TOONFACE_MODELS, else the shipped one)");
  eval_expression_cmd
      ->add_option("--only", eval_expression.only,
                   "Only these parts (repeatable; default: all): smile, costs, blinks, rest, "
                   "channels, tight, emotions")
      ->check(CLI::IsMember(td::kEvalExpressionParts));

  td::EvalArgs eval;
  auto* eval_cmd = app.add_subcommand("eval", "Print the tracker's measures with their baselines");
  eval_cmd->add_option("--data", eval.data_dir, kEvalDataHelp);
  eval_cmd
      ->add_option("--measure,-m", eval.measures,
                   "Only these measures (1..11, repeatable; default: all)")
      ->check(CLI::Range(1, 11));
  eval_cmd->add_option("--config", eval.config_path, "Measure the [tracker] settings of this file");
  eval_cmd
      ->add_option(
          "--afw-every", eval.afw_every,
          "Use every n-th annotated face of AFW and Menpo in measures 1, 2, 11 (quick runs)")
      ->check(CLI::Range(1, 337))
      ->capture_default_str();
  eval_cmd->add_option("--per-face", eval.per_face_path,
                       "Write measures 1-2 face by face to this CSV file (default: none)");
  eval_cmd->add_option("--pose-samples", eval.pose_tsv_path,
                       "Write measure 10 frame by frame to this TSV file (default: none)");

  // Every command logs the same way; a config's log.level applies later.
  td::setup_logging("info");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // CLI11's message names the flag ("--fps: Value 200 not in range 1 to
    // 120"); one line, as every other usage error.
    td::print_error(std::string(e.what()) + " (see --help)");
    return td::kExitUsage;
  }

  if (*run_cmd) return td::run_daemon(run);
  // Every other command stops on SIGTERM/SIGINT (daemon/signals.hpp) and
  // then exits 128 + the signal, after one line saying so.
  const td::StopOnSignal stop_on_signal;
  const int code = [&] {
    if (*replay_cmd) {
      if (const auto size = td::parse_size(replay_size)) {
        replay.width_px = size->width_px;
        replay.height_px = size->height_px;
      }
      return td::run_replay(replay);
    }
    if (*track_image_cmd) return td::run_track_image(track_image);
    if (*track_video_cmd) return td::run_track_video(track_video);
    if (*render_cmd) {
      const auto size = td::parse_size(render_size);
      render.width_px = size->width_px;
      render.height_px = size->height_px;
      return td::run_render(render);
    }
    if (*bench_cmd) return td::run_bench(bench);
    if (*portrait_cmd) return td::run_portrait(portrait);
    if (*eval_portrait_cmd) return td::run_eval_portrait(eval_portrait);
    if (*train_pose_cmd) return td::run_train_pose(train_pose);
    if (*train_smile_cmd) return td::run_train_smile(train_smile);
    if (*train_emotions_cmd) return td::run_train_emotions(train_emotions);
    if (*eval_expression_cmd) return td::run_eval_expression(eval_expression);
    if (*train_pdm_cmd) return td::run_train_pdm(train_pdm);
    if (*train_boxes_cmd) return td::run_train_boxes(train_boxes);
    if (*train_face3d_cmd) return td::run_train_face3d(train_face3d);
    if (*train_portrait_stats_cmd) return td::run_train_portrait_stats(train_portrait_stats);
    if (*eval_cmd) return td::run_eval(eval);
    if (*vdfes_sketches_cmd) return td::run_vdfes_sketches(vdfes_sketches);
    if (*vdfes_check_cmd) return td::run_vdfes_check(vdfes_check);
    if (*vdfes_build_cmd) return td::run_vdfes_build(vdfes_build);
    return td::kExitUsage;
  }();
  if (td::stop_requested()) {
    td::print_warning("stopped by " + td::stop_signal_name());
    return td::stop_exit_code();
  }
  return code;
}
