// graspflow: runs, checks, lists and draws stage graphs. docs/cli.md is the reference.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "bus/bus.h"
#include "cli/commands.h"
#include "cli/fold.h"
#include "cli/detector.h"
#include "cli/garments.h"
#include "cli/hanging.h"
#include "cli/mixed.h"
#include "cli/synth.h"
#include "cli/tactile.h"
#include "cli/trace.h"
#include "engine/allocator.h"

namespace {

void add_overrides(CLI::App* app, graspflow::Overrides& o) {
  app->add_option("--set", o.sets,
                  "Override a stage parameter or a section's setting: STAGE.PARAM=VALUE or SECTION.KEY=VALUE "
                  "(repeatable)");
  // Each of these is a section's key under a flag of its own, checked like the file's.
  const auto section_flag = [&](const char* flag, const char* section, const char* key, const char* help) {
    app->add_option_function<std::string>(
        flag, [&o, flag, section, key](const std::string& v) { o.section_sets.push_back({section, key, v, std::string(flag) + " " + v}); },
        help);
  };
  section_flag("--depth", "pipeline", "depth", "Frames in flight at most, 1 to 64 (overrides pipeline.depth)");
  section_flag("--workers", "pipeline", "workers", "Worker threads, 1 to 64 (overrides pipeline.workers)");
  section_flag("--mode", "pipeline", "mode", "offline or realtime (overrides pipeline.mode)");
  section_flag("--lcm-url", "lcm", "url", "LCM URL of the graph's LCM stages and statistics (overrides lcm.url)");
}

}  // namespace

int main(int argc, char** argv) {
  graspflow::cli::block_watched_signals();
  graspflow::keep_freed_memory();
  CLI::App app{"graspflow: a real-time pipelined dataflow engine for cloth grasp perception"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "graspflow 0.1.0");

  graspflow::cli::RunCommand run;
  auto* run_cmd = app.add_subcommand("run", "Run a graph file");
  run_cmd->add_option("graph", run.graph, "The graph file (YAML)")->required();
  add_overrides(run_cmd, run.overrides);
  run_cmd->add_option("--frames", run.frames, "Stop the source after N frames (default: when it ends)");
  run_cmd->add_option("--stats-json", run.stats_json, "Write the run's metrics as JSON to FILE");
  run_cmd->add_option("--trace", run.trace, "Write a Chrome/Perfetto trace (one slice per stage per frame) to FILE");
  run_cmd->add_flag("--cpu-time", run.cpu_time,
                    "Also measure each stage's CPU time (cpu_seconds; a system call per stage call)");
  run_cmd->add_flag("--quiet", run.quiet, "No progress line and no summary");
  run_cmd->add_option("--process", run.process,
                      "Run only this part of a graph split over processes (its stages' `process:`); the others run "
                      "as processes of their own, linked over LCM (docs/graph-files.md)");

  std::string check_graph;
  graspflow::Overrides check_overrides;
  graspflow::cli::PredictOptions predict;
  auto* check_cmd = app.add_subcommand("check", "Validate a graph file without running it (exit 2 on errors)");
  check_cmd->add_option("graph", check_graph, "The graph file (YAML)")->required();
  add_overrides(check_cmd, check_overrides);
  check_cmd->add_option("--predict", predict.profiles,
                        "Predict throughput, latency and bottleneck from the per-stage costs of an earlier run's "
                        "--stats-json (profiled with --cpu-time: at --depth 1 --workers 1, and for more workers "
                        "best also at that many; given twice or more, each worker count takes the profile of the "
                        "nearest)")
      ->check(CLI::ExistingFile);
  check_cmd->add_option("--predict-depths", predict.depths, "Depths to predict at (default: the graph's)")
      ->delimiter(',')->check(CLI::Range(1, 64));
  check_cmd->add_option("--predict-workers", predict.workers, "Worker counts to predict with (default: the graph's)")
      ->delimiter(',')->check(CLI::Range(1, 64));
  check_cmd->add_option("--predict-frames", predict.frames, "A run of this many frames (default: the profile's)")
      ->check(CLI::Range(1, 100000));
  check_cmd->add_option("--cores", predict.cores, "Cores the source and the workers share (default: this machine's)")
      ->check(CLI::Range(1, 1024));

  std::string stage_type;
  bool markdown = false;
  auto* stages_cmd = app.add_subcommand("stages", "List every stage type: ports, parameters, concurrency");
  stages_cmd->add_option("type", stage_type, "Show only this stage type");
  stages_cmd->add_flag("--markdown", markdown, "Write the listing as Markdown tables");

  std::string dot_graph;
  graspflow::Overrides dot_overrides;
  auto* dot_cmd = app.add_subcommand("dot", "Print a graph file as Graphviz DOT");
  dot_cmd->add_option("graph", dot_graph, "The graph file (YAML)")->required();
  add_overrides(dot_cmd, dot_overrides);

  graspflow::cli::SynthCommand synth;
  graspflow::cli::GarmentSynthCommand garment_synth;
  std::string synth_scene = "hanging_towels";
  graspflow::cli::MixedSynthCommand mixed_synth;
  auto* synth_cmd = app.add_subcommand("synth", "Write simulated data sets with ground truth: hanging towels "
                                                "(source 000), spread garments (source 003) or mixed piles (source 004)");
  synth_cmd->add_option("--scene", synth_scene,
                        "hanging_towels: sequences of a towel turned in view; spread_garments: garments on a table, "
                        "from above; mixed: RGB-D piles of rigid objects and towels, from above")
      ->capture_default_str()->check(CLI::IsMember({"hanging_towels", "spread_garments", "mixed"}));
  synth_cmd->add_option("--splits", mixed_synth.splits, "mixed: images of the train, val and test splits")
      ->capture_default_str();
  synth_cmd->add_option("--out", synth.out, "The data set's folder")->required();
  synth_cmd->add_option("--garments", garment_synth.per_category,
                        "spread_garments: images of each category (towel, trousers, two shirts)")->capture_default_str();
  synth_cmd->add_option("--cm-per-px", garment_synth.cm_per_px, "spread_garments: the table's scale in the image")
      ->capture_default_str()->check(CLI::Range(0.01, 10.0));
  synth_cmd->add_option("--towels", synth.towels, "Towels, each of a random size, colour and stiffness")
      ->capture_default_str();
  synth_cmd->add_option("--trials", synth.trials, "Sequences per towel: held by a point, then by a corner, ...")
      ->capture_default_str();
  synth_cmd->add_option("--seed", synth.seed, "Seed of everything drawn at random")->capture_default_str();
  synth_cmd->add_option("--views", synth.views, "Views per sequence")->capture_default_str();
  synth_cmd->add_option("--step-deg", synth.step_deg, "Rotation between views, degrees")->capture_default_str();
  synth_cmd->add_option("--width", synth.width, "Image width, px (spread_garments: 1280, mixed: 640 unless given)")->capture_default_str()->check(CLI::Range(64, 8192));
  synth_cmd->add_option("--height", synth.height, "Image height, px (spread_garments: 1024, mixed: 480 unless given)")->capture_default_str()->check(CLI::Range(64, 8192));
  synth_cmd->add_option("--format", synth.format, "Image files: jpg (quality 95) or png (spread_garments: png unless given)")->capture_default_str();
  synth_cmd->add_option("--jobs", synth.jobs, "Sequences simulated at once (default: one per core)");
  synth_cmd->add_flag("--flow-truth", synth.flow_truth,
                      "Also write flow/NNNNNN.flo: each left view's true flow to the previous one (16 MB a view at "
                      "1632x1224), which the flow.truth stage reads");

  graspflow::cli::EvalCommand eval;
  auto* eval_cmd = app.add_subcommand("eval", "Score a graph's corner detector and the Harris baselines on a data set");
  eval_cmd->add_option("--graph", eval.graph, "The graph file whose detector is scored")->required();
  eval_cmd->add_option("--dataset", eval.dataset, "A data set written by graspflow synth")->required();
  eval_cmd->add_option("--json", eval.json, "Also write the tables as JSON to FILE");
  eval_cmd->add_option("--set", eval.sets, "Override a stage parameter of the graph: STAGE.PARAM=VALUE (repeatable)");
  eval_cmd->add_option("--detections", eval.detections,
                       "Also write every frame's detections (each method) and truth as JSON to FILE");
  eval_cmd->add_option("--train-fraction", eval.train_fraction,
                       "Share of the towels the Harris baselines are tuned on")->capture_default_str()
      ->check(CLI::Range(0.0, 0.5));

  auto* tactile_cmd = app.add_subcommand("tactile", "Train and evaluate the fabric classifier on tactile recordings");
  tactile_cmd->require_subcommand(1);
  graspflow::cli::TactileTrainCommand tactile_train;
  auto* tactile_train_cmd = tactile_cmd->add_subcommand(
      "train", "Train a one-versus-one fabric classifier on BioTac recordings (source 003, section 2.2.2)");
  tactile_train_cmd->add_option("--data", tactile_train.data, "The recordings' folder (matM/matM_N_bio.csv)")->required();
  tactile_train_cmd->add_option("--out", tactile_train.out, "The model file to write (YAML)")->required();
  tactile_train_cmd->add_option("--seed", tactile_train.seed, "Seed of the split by recording")->capture_default_str();
  tactile_train_cmd->add_option("--train-fraction", tactile_train.train_fraction,
                                "Share of each material's recordings that trains (source 003: 0.6)")
      ->capture_default_str()->check(CLI::Range(0.05, 0.95));
  tactile_train_cmd->add_option("--per-material", tactile_train.per_material,
                                "Train on at most this many recordings of each material (0: the whole training share)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  tactile_train_cmd->add_option("--first-s", tactile_train.first_s,
                                "Classify from the first seconds of contact only (0: the whole slide)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  tactile_train_cmd->add_option("--threads", tactile_train.threads, "Threads (0: one per core)")->capture_default_str();
  graspflow::cli::TactileEvalCommand tactile_eval;
  auto* tactile_eval_cmd = tactile_cmd->add_subcommand(
      "eval", "Classify the recordings a model was not trained on: confusion matrix, accuracy per material");
  tactile_eval_cmd->add_option("--model", tactile_eval.model, "A model from graspflow tactile train")->required();
  tactile_eval_cmd->add_option("--data", tactile_eval.data, "The recordings' folder")->required();
  tactile_eval_cmd->add_option("--json", tactile_eval.json, "Also write the results as JSON to FILE");
  tactile_eval_cmd->add_option("--confusion-png", tactile_eval.confusion_png, "Also draw the confusion matrix to FILE");
  tactile_eval_cmd->add_option("--threads", tactile_eval.threads, "Threads (0: one per core)")->capture_default_str();

  auto* garments_cmd =
      app.add_subcommand("garments", "Learn and evaluate the polygonal models of spread garments (source 003, 4.2)");
  garments_cmd->require_subcommand(1);
  graspflow::cli::GarmentTrainCommand garment_train;
  auto* garments_train_cmd = garments_cmd->add_subcommand(
      "train", "Learn each category's polygonal model (angles and relative lengths) from a data set's truth");
  garments_train_cmd->add_option("--data", garment_train.data, "A data set of spread garments (graspflow synth "
                                                               "--scene spread_garments)")->required();
  garments_train_cmd->add_option("--out", garment_train.out, "The models file to write (YAML)")->required();
  garments_train_cmd->add_option("--pictures", garment_train.pictures,
                                 "Also draw each model (its classes on its best-fitting outline) into DIR");
  graspflow::cli::GarmentEvalCommand garment_eval;
  auto* garments_eval_cmd = garments_cmd->add_subcommand(
      "eval", "Segment, match and score every image of a data set: source 003's Table 1, recognition by lowest cost");
  garments_eval_cmd->add_option("--models", garment_eval.models, "A models file (graspflow garments train)")
      ->capture_default_str();
  garments_eval_cmd->add_option("--data", garment_eval.data, "A data set of spread garments")->required();
  garments_eval_cmd->add_option("--json", garment_eval.json, "Also write the tables as JSON to FILE");
  garments_eval_cmd->add_option("--pictures", garment_eval.pictures,
                                "Also draw each image's truth (red) and found landmarks (green) into DIR");
  garments_eval_cmd->add_option("--threads", garment_eval.threads, "Threads (0: one per core)")->capture_default_str();

  auto* hanging_cmd = app.add_subcommand(
      "hanging", "A garment hanging from one gripper (source 003): outline-point grasps (4.3), the lowest point in the cell (3.3.1)");
  hanging_cmd->require_subcommand(1);
  graspflow::cli::HangingEvalCommand hanging_eval;
  auto* hanging_eval_cmd = hanging_cmd->add_subcommand(
      "eval", "Source 003's grasp point selection on simulated hanging towels, judged by the cloth mesh (4.3.5's "
              "figures)");
  hanging_eval_cmd->add_option("--trials", hanging_eval.trials, "Towels, each of a random size, held at a random point")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  hanging_eval_cmd->add_option("--seed", hanging_eval.seed, "Seed of the first trial (trial i: seed + i)")
      ->capture_default_str();
  hanging_eval_cmd->add_option("--views", hanging_eval.views, "Views a full turn (source 003: 80 to 90)")
      ->capture_default_str()->check(CLI::Range(1, 720));
  hanging_eval_cmd->add_option("--turn-s", hanging_eval.turn_s,
                               "Seconds a full turn takes, turning steadily as the views are taken")
      ->capture_default_str()->check(CLI::Range(0.1, 3600.0));
  hanging_eval_cmd->add_option("--width", hanging_eval.width, "Depth image width, px")->capture_default_str()
      ->check(CLI::Range(64, 8192));
  hanging_eval_cmd->add_option("--height", hanging_eval.height, "Depth image height, px")->capture_default_str()
      ->check(CLI::Range(64, 8192));
  hanging_eval_cmd->add_option("--decide-after", hanging_eval.decide_after,
                               "A fold seen in more views than this ends the turning (source 003: 6)")
      ->capture_default_str()->check(CLI::Range(0, 720));
  hanging_eval_cmd->add_option("--at-least", hanging_eval.at_least,
                               "After a full turn, the most-seen fold if seen in more views than this (source 003: 3)")
      ->capture_default_str()->check(CLI::Range(0, 720));
  hanging_eval_cmd->add_option("--match-m", hanging_eval.match_m,
                               "A fold this near one seen before, in the garment's frame, is that fold seen again (m)")
      ->capture_default_str()->check(CLI::Range(0.001, 1.0));
  hanging_eval_cmd->add_option("--crease-m", hanging_eval.crease_m,
                               "grasp.outline's crease_m: a horizontal edge whose front layer recedes more than this "
                               "towards it is a crease (0: keep every horizontal edge, as source 003)")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  hanging_eval_cmd->add_flag("--single-view", hanging_eval.single_view,
                             "The collision test on the view's own points (as grasp.outline's), not on the views "
                             "of the turn so far merged (source 003's model)");
  hanging_eval_cmd->add_option("--max-checks", hanging_eval.max_checks, "Graspability checks a trial at most")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  hanging_eval_cmd->add_option("--threads", hanging_eval.threads, "Trials at once (0: one per core)")
      ->capture_default_str();
  hanging_eval_cmd->add_option("--json", hanging_eval.json, "Also write every trial's checks and the summary to FILE");
  hanging_eval_cmd->add_option("--pictures", hanging_eval.pictures,
                               "Draw each trial's grasp point on its view's depth, edges and folds into DIR");

  graspflow::unfold::LowestPointOptions hanging_trial;
  std::string hanging_report;
  auto* hanging_trial_cmd = hanging_cmd->add_subcommand(
      "trial", "Source 003's lowest-point regrasp (3.3.1) in a running simulated cell (tools/run-cell --scene "
               "hanging), judged by the world's truth");
  hanging_trial_cmd->add_option("--key-file", hanging_trial.key_file, "The key the drivers check commands with")
      ->required();
  hanging_trial_cmd->add_option("--graph", hanging_trial.graph, "The lowest point's graph, run live on the world's "
                                "RGB-D camera")->capture_default_str();
  add_overrides(hanging_trial_cmd, hanging_trial.graph_overrides);
  hanging_trial_cmd->add_option("--camera", hanging_trial.camera, "The world's camera to take pictures with")
      ->capture_default_str();
  hanging_trial_cmd->add_option("--hanging", hanging_trial.hanging, "Where the right gripper holds the towel up to be "
                                "seen (x y z, the arms' base frame)")->capture_default_str()->expected(3);
  hanging_trial_cmd->add_option("--max-views", hanging_trial.max_views, "Looks at most, the towel turned between them")
      ->capture_default_str()->check(CLI::Range(1, 64));
  hanging_trial_cmd->add_option("--turn-deg", hanging_trial.turn_deg, "Degrees the holding wrist turns between looks")
      ->capture_default_str()->check(CLI::Range(1.0, 180.0));
  hanging_trial_cmd->add_option("--speed", hanging_trial.speed, "Arm speed between places (m/s)")->capture_default_str()
      ->check(CLI::Range(0.01, 0.5));
  hanging_trial_cmd->add_option("--lowest-within-m", hanging_trial.lowest_within_m,
                                "A held node this near the towel's true lowest point holds it by that point (m)")
      ->capture_default_str()->check(CLI::Range(0.001, 1.0));
  hanging_trial_cmd->add_option("--world", hanging_trial.world, "The world's channel prefix")->capture_default_str();
  hanging_trial_cmd->add_option("--plan-channel", hanging_trial.plan_channel,
                                "Where the graph publishes its grasp plans")->capture_default_str();
  hanging_trial_cmd->add_option("--report", hanging_report, "Also write the trial's report to FILE");

  auto* detector_cmd = app.add_subcommand(
      "detector", "The rotated-box detector of objects mixed with towels (source 004): train, evaluate (Table 1), "
                  "its overlap measures");
  detector_cmd->require_subcommand(1);
  graspflow::cli::OverlapCurveCommand overlap_curve;
  auto* detector_overlaps_cmd = detector_cmd->add_subcommand(
      "overlaps", "Source 004's Fig. 4: IoU, ArIoU, RIoU, GIoU and GRIoU of two boxes as one turns about its centre");
  detector_overlaps_cmd->add_option("--out", overlap_curve.out, "The table to write (TSV, one row per degree)")
      ->required();
  detector_overlaps_cmd->add_option("--plot", overlap_curve.plot, "Also draw it with gnuplot into this PNG");
  graspflow::cli::DetectorTrainCommand detector_train;
  auto* detector_train_cmd = detector_cmd->add_subcommand(
      "train", "Train the rotated-box detector on a mixed-pile data set with one of Table 1's losses");
  detector_train_cmd->add_option("--data", detector_train.data, "A mixed-pile data set (graspflow synth --scene mixed)")
      ->required();
  detector_train_cmd->add_option("--out", detector_train.out, "The model file to write (libtorch archive)")->required();
  detector_train_cmd->add_option("--loss", detector_train.loss, "mse, gariou (L_GArIoU) or griou (L_GRIoU)")
      ->capture_default_str();
  detector_train_cmd->add_option("--measure", detector_train.measure,
                                 "mse only: the overlap that picks anchors and ignores the background, ariou or riou "
                                 "(gariou uses ariou, griou riou)")->capture_default_str();
  detector_train_cmd->add_option("--epochs", detector_train.epochs, "Passes over the training split")->capture_default_str();
  detector_train_cmd->add_option("--batch", detector_train.batch, "Images per step")->capture_default_str();
  detector_train_cmd->add_option("--learning-rate", detector_train.learning_rate, "Adam's, decayed by a cosine to a twentieth")
      ->capture_default_str();
  detector_train_cmd->add_option("--seed", detector_train.seed, "Seed of the weights, the order and the flips")
      ->capture_default_str();
  detector_train_cmd->add_option("--limit", detector_train.limit, "At most this many training images (0: all)")
      ->capture_default_str();
  detector_train_cmd->add_option("--threads", detector_train.threads, "libtorch threads (0: one per core)")
      ->capture_default_str();
  detector_train_cmd->add_option("--stop-after", detector_train.stop_after,
                                 "Run at most this many epochs now, to go on later with --resume (0: to the end)")
      ->capture_default_str();
  detector_train_cmd->add_flag("--resume", detector_train.resume, "Go on from the last epoch the model file's history has");
  detector_train_cmd->add_flag("--eq5-angles", detector_train.eq5_angles,
                               "The box's angle is its anchor's alone (source 004's Eq. 5), no offset within it");
  graspflow::cli::DetectorEvalCommand detector_eval;
  auto* detector_eval_cmd = detector_cmd->add_subcommand(
      "eval", "AP and AP75 of trained detectors on a split by RIoU, ArIoU and exact IoU: source 004's Table 1");
  detector_eval_cmd->add_option("--data", detector_eval.data, "A mixed-pile data set")->required();
  detector_eval_cmd->add_option("--model", detector_eval.models, "A model file (repeatable: one row each)")->required();
  detector_eval_cmd->add_option("--split", detector_eval.split, "train, val or test")->capture_default_str();
  detector_eval_cmd->add_option("--score-threshold", detector_eval.score_threshold,
                                "Detections scoring less are dropped before NMS")->capture_default_str();
  detector_eval_cmd->add_option("--limit", detector_eval.limit, "At most this many images (0: all)")->capture_default_str();
  detector_eval_cmd->add_option("--json", detector_eval.json, "Also write every figure as JSON to FILE");
  detector_eval_cmd->add_option("--pictures", detector_eval.pictures,
                                "Draw the last model's detections (by kind) and the truth (white) on each image into DIR");

  bool fold_dot = false;
  auto* fold_states_cmd = app.add_subcommand(
      "fold-states", "Print the towel-folding procedure's state machine (source 000, Fig. 2) as declared");
  fold_states_cmd->add_flag("--dot", fold_dot, "As Graphviz DOT: graspflow fold-states --dot | dot -Tpng -o fig2.png");

  graspflow::fold::TrialOptions fold_trial;
  std::string fold_report;
  auto* fold_cmd = app.add_subcommand(
      "fold", "Run one towel-folding trial (source 000, section IV) in a running simulated cell (tools/run-cell)");
  fold_cmd->add_option("--key-file", fold_trial.key_file, "The key the drivers check commands with")->required();
  fold_cmd->add_option("--graph", fold_trial.graph, "The corner detector's graph, run live on the world's stereo pairs")
      ->capture_default_str();
  add_overrides(fold_cmd, fold_trial.graph_overrides);
  fold_cmd->add_option("--trial", fold_trial.trial, "The trial's number, in procedure_state_t")->capture_default_str();
  fold_cmd->add_option("--views", fold_trial.views, "Views a corner attempt (source 000: 16)")->capture_default_str()
      ->check(CLI::Range(1, 64));
  fold_cmd->add_option("--turn-deg", fold_trial.turn_deg, "Degrees between views (source 000: 12)")
      ->capture_default_str()->check(CLI::Range(1.0, 45.0));
  fold_cmd->add_option("--speed", fold_trial.speed, "Arm speed between places (m/s)")->capture_default_str()
      ->check(CLI::Range(0.01, 0.5));
  fold_cmd->add_option("--max-pickups", fold_trial.max_pickups,
                       "Pickups a trial gets (the first and each after a drop to the pile) before it gives up")
      ->capture_default_str()->check(CLI::Range(1, 100));
  fold_cmd->add_option("--world", fold_trial.world, "The world's channel prefix")->capture_default_str();
  fold_cmd->add_option("--procedure-channel", fold_trial.procedure_channel,
                       "Where each transition goes (graspflow_msgs.procedure_state_t)")->capture_default_str();
  fold_cmd->add_option("--plan-channel", fold_trial.plan_channel, "Where the graph publishes its grasp plans")
      ->capture_default_str();
  fold_cmd->add_option("--report", fold_report, "Also write the trial's report to FILE");
  fold_cmd->add_option("--pictures", fold_trial.pictures,
                       "Write what each untwist check saw to DIR: the left eye's image, the foreground in colour, "
                       "the grips and the fitted rectangle drawn (untwist-N.jpg); each top-camera picture with the "
                       "towel's rectangle (table-N.jpg); and, for each fold, the cloth by the world's truth from above "
                       "and from the side at each point of the arc and once settled (fold-F-K.png)");
  std::string fold_from = "pickup";
  fold_cmd->add_option("--from", fold_from, "Begin in this state: pickup, or untwist on a cell started with "
                       "graspflow-world --scene two_corners")
      ->capture_default_str()->check(CLI::IsMember({"pickup", "untwist"}));
  std::string fold_until = "done";
  fold_cmd->add_option("--until", fold_until, "End the trial on entering this state: second_corner (a corner held), "
                       "untwist (two held), spread (untwisted and checked: spread or spread_long) or done (folded, "
                       "stacked, the pile empty)")
      ->capture_default_str()->check(CLI::IsMember({"second_corner", "untwist", "spread", "done"}));

  std::string key_path;
  auto* keygen_cmd = app.add_subcommand("keygen", "Write a fresh key for signing arm and gripper commands");
  keygen_cmd->add_option("file", key_path, "The key file to create (never overwritten)")->required();

  graspflow::cli::TraceCommand trace_merge;
  auto* trace_cmd = app.add_subcommand(
      "trace", "Merge the --trace files of several processes (graphs and drivers) into one Perfetto timeline on one "
               "clock, each frame's hops between them drawn and measured (exit 1 when nothing links them or the "
               "clocks disagree)");
  trace_cmd->add_option("files", trace_merge.inputs, "Trace files: graspflow run --trace, a driver's --trace")
      ->required()
      ->check(CLI::ExistingFile);
  trace_cmd->add_option("--out,-o", trace_merge.out, "The merged trace to write")->required();

  std::string spy_url;
  auto* spy_cmd = app.add_subcommand("spy", "Start lcm-spy with every graspflow message type decoded");
  spy_cmd->add_option("--lcm-url", spy_url, std::string("LCM URL (default: ") + graspflow::bus::kDefaultUrl + ")");

  // CLI11 would answer `graspflow frobnicate --help` with the main help and exit 0: a word that
  // names no subcommand is a usage error before any flag is read.
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->get_name() == argv[1];
    if (!known) {
      std::fprintf(stderr, "graspflow: no command '%s' (graspflow --help lists them)\n", argv[1]);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Usage errors exit 2, like a bad graph file; --help and --version exit 0.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  if (*run_cmd) return graspflow::cli::run(run);
  if (*check_cmd) return graspflow::cli::check(check_graph, check_overrides, predict);
  if (*stages_cmd) return graspflow::cli::list_stages(stage_type, markdown);
  if (*dot_cmd) return graspflow::cli::dot(dot_graph, dot_overrides);
  if (*synth_cmd && synth_scene == "spread_garments") {
    // The options both scenes share; --width and --height default to source 003's 1280x1024.
    garment_synth.out = synth.out;
    garment_synth.seed = synth.seed;
    garment_synth.jobs = synth.jobs;
    if (synth_cmd->count("--width")) garment_synth.width = synth.width;
    if (synth_cmd->count("--height")) garment_synth.height = synth.height;
    garment_synth.format = synth_cmd->count("--format") ? synth.format : "png";
    for (const char* towel_only : {"--towels", "--trials", "--views", "--step-deg", "--flow-truth"})
      if (synth_cmd->count(towel_only)) {
        std::fprintf(stderr, "graspflow synth: %s is an option of --scene hanging_towels\n", towel_only);
        return 2;
      }
    return graspflow::cli::garment_synth(garment_synth);
  }
  if (*synth_cmd && synth_scene == "mixed") {
    mixed_synth.out = synth.out;
    mixed_synth.seed = synth.seed;
    mixed_synth.jobs = synth.jobs;
    if (synth_cmd->count("--width")) mixed_synth.width = synth.width;
    if (synth_cmd->count("--height")) mixed_synth.height = synth.height;
    for (const char* other : {"--towels", "--trials", "--views", "--step-deg", "--flow-truth", "--garments",
                              "--cm-per-px", "--format"})
      if (synth_cmd->count(other)) {
        std::fprintf(stderr, "graspflow synth: %s is not an option of --scene mixed\n", other);
        return 2;
      }
    return graspflow::cli::mixed_synth(mixed_synth);
  }
  if (*synth_cmd && synth_cmd->count("--splits")) {
    std::fprintf(stderr, "graspflow synth: --splits is an option of --scene mixed\n");
    return 2;
  }
  if (*synth_cmd) {
    if (synth_cmd->count("--garments") || synth_cmd->count("--cm-per-px")) {
      std::fprintf(stderr, "graspflow synth: --garments and --cm-per-px are options of --scene spread_garments\n");
      return 2;
    }
    return graspflow::cli::synth(synth);
  }
  if (*eval_cmd) return graspflow::cli::evaluate(eval);
  if (*hanging_eval_cmd) return graspflow::cli::hanging_eval(hanging_eval);
  if (*hanging_trial_cmd) return graspflow::cli::hanging_trial(hanging_trial, hanging_report);
  if (*detector_overlaps_cmd) return graspflow::cli::overlap_curve(overlap_curve);
  if (*detector_train_cmd) return graspflow::cli::detector_train(detector_train);
  if (*detector_eval_cmd) return graspflow::cli::detector_eval(detector_eval);
  if (*garments_train_cmd) return graspflow::cli::garment_train(garment_train);
  if (*garments_eval_cmd) return graspflow::cli::garment_eval(garment_eval);
  if (*tactile_train_cmd) return graspflow::cli::tactile_train(tactile_train);
  if (*tactile_eval_cmd) return graspflow::cli::tactile_eval(tactile_eval);
  if (*fold_states_cmd) return graspflow::cli::fold_states(fold_dot);
  if (*fold_cmd) {
    fold_trial.until = *graspflow::fold::state_named(fold_until);
    fold_trial.from = *graspflow::fold::state_named(fold_from);
    return graspflow::cli::fold_trial(fold_trial, fold_report);
  }
  if (*keygen_cmd) return graspflow::cli::keygen(key_path);
  if (*spy_cmd) return graspflow::cli::spy(spy_url);
  if (*trace_cmd) return graspflow::cli::trace(trace_merge);
  return 2;
}
