// `caoa export-weights`: the weights of a SEM, OCAM or retrieval training checkpoint, without the
// optimizer state, as the file a models folder holds (models/README.md).
#pragma once

#include <string>

namespace caoa {

// Loads a SEM, OCAM or retrieval checkpoint and saves its weights only (atomically) to `out`;
// returns the kind ("ocam", "sem", "retrieval"). Throws InputError when the file is none of them
// (with each loader's reason), or `out` is a folder or cannot be written.
std::string ExportWeights(const std::string& checkpoint, const std::string& out);

}  // namespace caoa
