// `caoa train-sem`, `caoa train-ocam`, `caoa train-retrieval`, `caoa eval-pose` and
// `caoa eval-retrieval`: option
// parsing of the jobs in pipeline/align_train_jobs.h, which train and evaluate the alignment
// networks on a CAD library (ShapeNet layout) and a completion dataset.
#pragma once

namespace caoa {

int RunTrainSem(int argc, char** argv);
int RunTrainOcam(int argc, char** argv);
int RunTrainRetrieval(int argc, char** argv);
int RunEvalPose(int argc, char** argv);
// `caoa eval-sem`: accuracy / F1 of SEM weights on the library's labelled held-out models.
int RunEvalSem(int argc, char** argv);
// `caoa eval-retrieval`: top-1 / top-5 retrieval of held-out dataset objects (RunRetrievalEvalJob).
int RunEvalRetrieval(int argc, char** argv);

// `caoa export-weights` (align/export_weights.h).
int RunExportWeights(int argc, char** argv);
// `caoa weights-info FILE...`: kind, options, epoch and fingerprint of weights / checkpoint files
// of any network and layout (nn/checkpoint.h DescribeWeightsFile).
int RunWeightsInfo(int argc, char** argv);

}  // namespace caoa
