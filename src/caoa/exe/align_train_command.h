// `caoa train-sem`, `caoa train-ocam`, `caoa train-retrieval` and `caoa eval-pose`: training and
// evaluation of the alignment networks on a CAD library (ShapeNet layout, sim/cad_library.h) and
// a completion dataset (dataset/storage.h) whose samples carry scan_from_cad.
#pragma once

#include <string>

namespace caoa {

struct AlignDataOptions {
  std::string library;        // CAD library root (ListCadLibrary).
  std::string dataset_dir;    // Completion dataset folder and name (DatasetReader::Open).
  std::string dataset_name;
  std::string sem_checkpoint; // SEM weights for the symmetry vectors ("" = OCAM without SEM).
  bool use_partial = false;   // Objects from the partial scan points instead of the completion.
  // CAPCM weights: objects are the CAPCM completions of the partial points (with the sample's
  // context when the model uses context), i.e. exactly what `caoa align` feeds OCAM and retrieval.
  // "" = the ground-truth completion (or the partial points with use_partial).
  std::string capcm_weights;
  int cad_points = 2048;      // CAD surface samples per model.
  int max_samples = 0;        // 0 = all.
  void Check() const;         // Throws InputError.
};

int RunTrainSem(int argc, char** argv);
int RunTrainOcam(int argc, char** argv);
int RunTrainRetrieval(int argc, char** argv);
int RunEvalPose(int argc, char** argv);

// Loads a SEM, OCAM or retrieval checkpoint and saves its weights only (atomically) to `out`;
// returns the kind. Throws InputError when the file is none of them.
std::string ExportWeights(const std::string& checkpoint, const std::string& out);
int RunExportWeights(int argc, char** argv);
// `caoa weights-info FILE...`: kind, options, epoch and fingerprint of weights / checkpoint files
// of any network and layout (nn/checkpoint.h DescribeWeightsFile).
int RunWeightsInfo(int argc, char** argv);

}  // namespace caoa
