// `caoa train-capcm` and `caoa eval-completion`: CAPCM training and completion evaluation.
// (Register in commands.cc; link caoa_capcm into caoa_exe_lib.)
#pragma once

namespace caoa {

// caoa train-capcm --data DIR --name NAME --out DIR [--epochs 200 --batch-size 8 --resume ...]
int RunTrainCapcm(int argc, char** argv);
// caoa eval-completion --weights FILE --data DIR --name NAME [--split test --picture out.png]
int RunEvalCompletion(int argc, char** argv);
// caoa compare-completion: one PNG with the completions of several models side by side.
int RunCompareCompletion(int argc, char** argv);

}  // namespace caoa
