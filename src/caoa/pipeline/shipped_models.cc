#include "caoa/pipeline/shipped_models.h"

#include <cstdlib>

// Set by pipeline/CMakeLists.txt to the source tree's models/ folder; the fallbacks are relative
// to the working directory.
#ifndef CAOA_DEFAULT_MODELS_DIR
#define CAOA_DEFAULT_MODELS_DIR "models/caoa"
#endif
#ifndef CAOA_DEFAULT_SEGMENTER
#define CAOA_DEFAULT_SEGMENTER "models/segmenter/segmenter.json"
#endif

namespace caoa {

std::string DefaultModelsDir() {
  if (const char* env = std::getenv("CAOA_MODELS"); env != nullptr && *env != '\0') return env;
  return CAOA_DEFAULT_MODELS_DIR;
}

std::string DefaultSegmenterPath() {
  if (const char* env = std::getenv("CAOA_SEGMENTER"); env != nullptr && *env != '\0') return env;
  return CAOA_DEFAULT_SEGMENTER;
}

}  // namespace caoa
