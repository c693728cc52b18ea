// The `caoa` command line: one binary, one subcommand per job. Each RunX(argc, argv) only parses
// options (CLI11) and calls a testable library function; errors become messages and exit codes:
//   0 success, 1 the job ran but reported failures, 2 bad input or usage, 3 internal error.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "caoa/dataset/sample.h"

namespace CLI {
class App;
}  // namespace CLI

namespace caoa {

struct DistributedOptions;

// Parses a subcommand's options: -1 when parsed (go on), otherwise the exit code to return
// (0 after --help, 2 for a usage error; CLI11 has printed the message). Every option's default
// is shown in --help (ShowDefaults).
int ParseCommandOptions(CLI::App* app, int argc, char** argv);
// Shows the current value of every option's variable as its default in --help (CLI11's
// capture_default_str), as ParseCommandOptions does before parsing. Flags, and options whose
// default is empty (an empty path or list), show none.
void ShowDefaults(CLI::App* app);
// The data-parallel options of a trainer (nn/distributed.h): the launcher's environment (RANK,
// WORLD_SIZE, MASTER_ADDR, MASTER_PORT, as torchrun sets them) is read now and the flags
// --rank, --world-size, --master-addr, --master-port, --init-file, --dist-timeout override it.
void AddDistributedOptions(CLI::App* app, DistributedOptions* options);

struct Command {
  std::string name;
  std::string summary;
  std::function<int(int, char**)> run;  // argv[0] is the subcommand name.
};

const std::vector<Command>& AllCommands();
// `caoa <group> <kind> [options]`: runs the kind named by argv[1] (usage with no kind).
int RunSubcommand(const std::string& group, const std::vector<Command>& subcommands, int argc,
                  char** argv);

// Dispatches `caoa <command> [options]`; catches every exception.
int RunCommandLine(int argc, char** argv);

int RunHelp(int argc, char** argv);
int RunVersion(int argc, char** argv);
int RunEval(int argc, char** argv);
int RunSimulate(int argc, char** argv);
int RunGtToCsv(int argc, char** argv);
int RunDataset(int argc, char** argv);  // Dispatches to the kinds below.
int RunTrain(int argc, char** argv);    // sem | ocam | retrieval.
int RunDatasetS2c(int argc, char** argv);
int RunDatasetView(int argc, char** argv);
int RunDatasetSynthetic(DatasetKind kind, int argc, char** argv);

}  // namespace caoa
