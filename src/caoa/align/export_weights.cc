#include "caoa/align/export_weights.h"

#include <optional>
#include <vector>

#include "caoa/align/ocam.h"
#include "caoa/align/retrieval.h"
#include "caoa/align/sem.h"
#include "caoa/dataset/storage.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

std::string ExportWeights(const std::string& checkpoint, const std::string& out) {
  CAOA_CHECK_INPUT(FileExists(checkpoint), checkpoint, "checkpoint not found");
  // The output folder first: a failing write must not read as a refused checkpoint.
  CAOA_CHECK_INPUT(!DirectoryExists(out), out, "is a folder; give the weights file to write");
  EnsureWritableFolder(Dirname(out).empty() ? "." : Dirname(out));
  // Each loader refuses a checkpoint of another network kind with an InputError; only the load
  // is tried, the save of the accepted network is outside (its errors are its own).
  std::vector<std::string> refusals;
  const auto attempt = [&](const char* kind, const auto& load) -> bool {
    std::optional<decltype(load())> net;
    try {
      net.emplace(load());
    } catch (const InputError& error) {
      refusals.push_back(std::string(kind) + ": " + error.what());
      return false;
    }
    net->Save(out);
    return true;
  };
  if (attempt("ocam", [&] { return AlignmentNet::Load(checkpoint); })) return "ocam";
  if (attempt("sem", [&] { return SymmetryEncoder::Load(checkpoint); })) return "sem";
  if (attempt("retrieval", [&] { return DescriptorNet::Load(checkpoint); })) return "retrieval";
  std::string reasons;
  for (const std::string& refusal : refusals) reasons += (reasons.empty() ? "" : "; ") + refusal;
  throw InputError(checkpoint, "not an OCAM, SEM or retrieval checkpoint (" + reasons + ")");
}

}  // namespace caoa
