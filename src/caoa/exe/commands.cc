#include "caoa/exe/commands.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "caoa/exe/align_command.h"
#include "caoa/exe/align_train_command.h"
#include "caoa/exe/capcm_command.h"
#include "caoa/exe/library_command.h"
#include "caoa/exe/segment_command.h"
#include "caoa/exe/view_command.h"
#include "caoa/nn/distributed.h"
#include "caoa/nn/runtime.h"
#include "caoa/pipeline/shipped_models.h"
#include "caoa/util/check.h"
#include "caoa/util/logging.h"
#include "caoa/util/version.h"

namespace caoa {

int ParseCommandOptions(CLI::App* app, int argc, char** argv) {
  CLI::Option* config =
      app->set_config("--config", "",
                      "read options from this TOML / INI file (key = value per option, as "
                      "--print-config writes it); the command line overrides it");
  bool print_config = false;
  app->add_flag("--print-config", print_config,
                "print the options in effect as a --config file (TOML) and exit without running")
      ->configurable(false);
  app->allow_config_extras(CLI::config_extras_mode::error);  // An unknown key is an error.
  ShowDefaults(app);
  try {
    app->parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0 || config->count() == 0) {
      return app->exit(error) == 0 ? 0 : 2;
    }
    // With --config the message names the file: the error may come from it.
    const std::string file = config->as<std::string>();
    const bool from_file = dynamic_cast<const CLI::ConfigError*>(&error) != nullptr ||
                           dynamic_cast<const CLI::FileError*>(&error) != nullptr;
    std::string what = error.what();
    // CLI11's words for an unknown key or a line that is no `key = value`.
    const std::string unparsed = "INI was not able to parse ";
    if (what.rfind(unparsed, 0) == 0) {
      what = "'" + what.substr(unparsed.size()) +
             "' is not an option of this command, or not a `key = value` line";
    }
    const std::string message = from_file ? "config file " + file + ": " + what
                                          : std::string(error.what()) +
                                                " (options from the command line and config file " +
                                                file + ")";
    std::fprintf(stderr, "%s: error: %s\n", app->get_name().c_str(), message.c_str());
    return 2;
  }
  if (print_config) {
    // Every option not given takes its default as its value, so that config_to_str writes the
    // options in effect in the same form as given ones (a list default "[a,b]" as a list): the
    // printout read back prints the same. Flags are off unless given (every caoa flag is off by
    // default); options with an empty default are listed as not set.
    std::string unset;
    for (CLI::Option* option : app->get_options()) {
      if (!option->get_configurable() || option->count() > 0) continue;
      if (option->get_expected_min() == 0) {
        option->add_result("false");
      } else if (!option->get_default_str().empty()) {
        option->add_result(option->get_default_str());
      } else {
        unset += (unset.empty() ? "" : ", ") + option->get_single_name();
      }
    }
    std::printf("# %s %s: the options in effect; rerun with `%s --config FILE`\n",
                app->get_name().c_str(), CAOA_VERSION, app->get_name().c_str());
    std::printf("%s",
                app->config_to_str(/*default_also=*/false, /*write_description=*/true).c_str());
    if (!unset.empty()) std::printf("\n# Not set (empty by default): %s\n", unset.c_str());
    return 0;
  }
  return -1;
}

void AddDistributedOptions(CLI::App* app, DistributedOptions* options) {
  ApplyLauncherEnvironment(options);
  app->add_option("--rank", options->rank, "this process's rank (0 writes every file; env RANK)");
  app->add_option("--world-size", options->world_size,
                  "data-parallel processes; 1 = one process, as without these flags (env "
                  "WORLD_SIZE)");
  app->add_option("--master-addr", options->master_addr,
                  "host of rank 0's TCPStore (env MASTER_ADDR)");
  app->add_option("--master-port", options->master_port,
                  "port of rank 0's TCPStore (env MASTER_PORT)");
  app->add_option("--init-file", options->init_file,
                  "rendezvous through this new file (c10d FileStore on a shared folder) instead "
                  "of the TCPStore");
  app->add_option("--dist-timeout", options->timeout_s,
                  "seconds a rank waits for the others before it fails");
}

void ShowDefaults(CLI::App* app) {
  for (CLI::Option* option : app->get_options()) {
    option->capture_default_str();
    if (option->get_default_str() == "[]") option->default_str("");
  }
}

const std::vector<Command>& AllCommands() {
  static const std::vector<Command> kCommands = {
      {"help", "List the subcommands", RunHelp},
      {"demo", "Simulate a small scene, align it with the shipped weights, score it", RunDemo},
      {"align", "Align CAD models to scans: CAOA, or the FPFH / SHOT baselines", RunAlign},
      {"view", "Interactive 3D pages of an alignment result (three.js, open from file://)",
       RunView},
      {"benchmark", "Regenerate the paper's Table 1, claims and Table 3 on a simulated world",
       RunBenchmarkCommand},
      {"version", "Print the version and the LibTorch / BLAS runtime", RunVersion},
      {"simulate", "Generate a simulated world (CAD library, rooms, RGB-D scans, annotations)",
       RunSimulate},
      {"eval", "Score Scan2CAD prediction CSVs exactly like the public benchmark", RunEval},
      {"gt-to-csv", "Write annotated ground truth as benchmark prediction CSVs", RunGtToCsv},
      {"dataset",
       "Build completion datasets: s2c | sn-indoor | pcn | shapenet55 | shapenet34 | view",
       RunDataset},
      {"train", "Train a network: capcm | sem | ocam | retrieval | segmenter", RunTrain},
      {"library",
       "CAD libraries: import-vox (the real Scan2CAD pool) | mesh-error | label (Scan2CAD symmetry labels, ScanNet splits)",
       RunLibrary},
      {"segment", "Instance masks from the built-in segmenter (ScanNet prediction format)",
       RunSegment},
      {"eval-segmenter", "Instance AP, recall and category confusions of a segmenter on a world",
       RunEvalSegmenter},
      {"eval-completion", "CD-L1 / CD-L2 (x1000) of a CAPCM model on a completion dataset",
       RunEvalCompletion},
      {"compare-completion", "PNG of several CAPCM models' completions side by side",
       RunCompareCompletion},
      {"eval-boxes", "Box-level check of one annotated scan (e.g. the real scene0000_00)",
       RunEvalBoxes},
      {"benchmark-scan",
       "One annotated real scan as a 9-DoF Scan2CAD benchmark scan, with a per-object table",
       RunBenchmarkScan},
      {"scan-stats",
       "A scan beside its posed CAD models: observed share, mask leakage, density, segments",
       RunScanStats},
      {"export-weights", "Weights of a SEM / OCAM / retrieval checkpoint for a models folder",
       RunExportWeights},
      {"eval-pose", "Pose error distributions of OCAM on a completion dataset", RunEvalPose},
      {"eval-sem", "SEM accuracy / F1 on the CAD library's held-out models", RunEvalSem},
      {"eval-retrieval", "Top-1 / top-5 CAD retrieval of held-out objects (whole / category)",
       RunEvalRetrieval},
      {"weights-info", "Kind, options, epoch and fingerprint of weights / checkpoint files",
       RunWeightsInfo},
  };
  return kCommands;
}

int RunHelp(int, char**) {
  std::printf("caoa %s: Completion-Assisted Object-CAD Alignment\n\n", CAOA_VERSION);
  std::printf("usage: caoa <command> [options]   (caoa <command> --help for its options)\n\n");
  for (const Command& command : AllCommands()) {
    std::printf("  %-12s %s\n", command.name.c_str(), command.summary.c_str());
  }
  return 0;
}

int RunVersion(int argc, char** argv) {
  CLI::App app("Print the version and the LibTorch / BLAS runtime", "caoa version");
  bool measure = false;
  app.add_flag("--measure", measure, "Also time a 1024^3 float matrix product");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  ConfigureTorchThreads(0);
  const TorchRuntimeInfo info = ProbeTorchRuntime(measure);
  std::printf("caoa %s\n", CAOA_VERSION);
  // Where the shipped models are found (shipped_models.h), or every place searched.
  auto where = [](const std::string& found, const std::vector<std::string>& searched) {
    if (!found.empty()) return found;
    std::string list;
    for (const std::string& path : searched) list += (list.empty() ? "" : ", ") + path;
    return "not found (searched " + list + ")";
  };
  std::printf("models %s\n", where(FindModelsDir(), ModelsDirCandidates()).c_str());
  std::printf("segmenter %s\n", where(FindSegmenterPath(), SegmenterCandidates()).c_str());
  std::printf("libtorch %s, %d threads\n", info.torch_version.c_str(), info.num_threads);
  std::printf("blas %s (%s)\n", info.blas_library.empty() ? "not found" : info.blas_library.c_str(),
              info.uses_openblas ? "OpenBLAS" : "NOT OpenBLAS: install libopenblas0-pthread");
  if (info.blas_threads > 0) std::printf("blas threads %d\n", info.blas_threads);
  if (measure) std::printf("matmul 1024^3 float: %.1f GFLOP/s\n", info.matmul_gflops);
  return info.uses_openblas ? 0 : 1;
}

int RunSubcommand(const std::string& group, const std::vector<Command>& subcommands, int argc,
                  char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::printf("usage: caoa %s <kind> [options]\n\n", group.c_str());
    for (const Command& command : subcommands) {
      std::printf("  %-12s %s\n", command.name.c_str(), command.summary.c_str());
    }
    return argc < 2 ? 2 : 0;
  }
  for (const Command& command : subcommands) {
    if (command.name == argv[1]) return command.run(argc - 1, argv + 1);
  }
  throw InputError("caoa " + group, std::string("unknown kind '") + argv[1] + "'");
}

int RunDataset(int argc, char** argv) {
  static const std::vector<Command> kKinds = {
      {"s2c", "S2C-Completion pairs from scans + Scan2CAD annotations + CAD models", RunDatasetS2c},
      {"sn-indoor", "SN-Indoor: ray-cast multi-view partials, non-linear crops, noise",
       [](int c, char** v) { return RunDatasetSynthetic(DatasetKind::kSnIndoor, c, v); }},
      {"pcn", "PCN style: back-projected depth of 8 random views",
       [](int c, char** v) { return RunDatasetSynthetic(DatasetKind::kPcn, c, v); }},
      {"shapenet55", "ShapeNet-55 style: nearest 25/50/75% to a viewpoint cropped",
       [](int c, char** v) { return RunDatasetSynthetic(DatasetKind::kShapeNet55, c, v); }},
      {"shapenet34", "ShapeNet-34 style: as ShapeNet-55, with unseen test categories",
       [](int c, char** v) { return RunDatasetSynthetic(DatasetKind::kShapeNet34, c, v); }},
      {"view", "PNG of a few samples (object, context, target)", RunDatasetView},
  };
  return RunSubcommand("dataset", kKinds, argc, argv);
}

int RunTrain(int argc, char** argv) {
  static const std::vector<Command> kKinds = {
      {"capcm", "CAPCM: context-aware point cloud completion", RunTrainCapcm},
      {"sem", "SEM: symmetry encoder on CAD models (binary or four-class)", RunTrainSem},
      {"ocam", "OCAM: Siamese 3D CNN alignment network", RunTrainOcam},
      {"retrieval", "Descriptor network for CAD retrieval", RunTrainRetrieval},
      {"segmenter", "The built-in instance segmenter (random forest)", RunTrainSegmenter},
  };
  return RunSubcommand("train", kKinds, argc, argv);
}

int RunCommandLine(int argc, char** argv) {
  InitLogging(argc > 0 ? argv[0] : "caoa");
  if (argc < 2) {
    RunHelp(0, nullptr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h") return RunHelp(0, nullptr);
  if (name == "--version") return RunVersion(1, argv + 1);
  for (const Command& command : AllCommands()) {
    if (command.name != name) continue;
    try {
      return command.run(argc - 1, argv + 1);
    } catch (const InputError& error) {
      std::fprintf(stderr, "caoa %s: error: %s\n", name.c_str(), error.what());
      return 2;
    } catch (const std::exception& error) {
      std::fprintf(stderr, "caoa %s: internal error: %s\n", name.c_str(), error.what());
      return 3;
    }
  }
  std::fprintf(stderr, "caoa: unknown command '%s' (see 'caoa help')\n", name.c_str());
  return 2;
}

}  // namespace caoa
