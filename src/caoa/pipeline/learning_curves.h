// PNG learning curves of the trainings, drawn from their epoch records: the training code (nn/,
// align/, capcm/) writes CSV only, and `caoa train` passes these writers as the loop's
// on_epoch_end, so that the curve is redrawn after every epoch as before.
#pragma once

#include <string>
#include <vector>

#include "caoa/nn/training_log.h"

namespace caoa {

// SEM, OCAM, retrieval: train and validation loss per epoch, titled "<name> learning curve".
void WriteLossCurve(const std::string& path, const std::string& title,
                    const std::vector<EpochRecord>& history);
// CAPCM: train loss and, when the last epoch was validated, validation CD-L1 (dataset units;
// the metric val_cd_l1_x1000 / 1000), log scale.
void WriteCapcmCurve(const std::string& path, const std::vector<EpochRecord>& history);

// <dir>/<name>_curve.png with WriteLossCurve.
EpochCallback LossCurveWriter(const std::string& dir, const std::string& name);
// <dir>/curve.png with WriteCapcmCurve.
EpochCallback CapcmCurveWriter(const std::string& dir);

}  // namespace caoa
