// Where `caoa align`, `caoa demo`, `caoa benchmark` and `caoa segment` find the weights and the
// segmenter committed under models/ when not told otherwise.
#pragma once

#include <string>

namespace caoa {

// The shipped weights: $CAOA_MODELS when set, else <source tree>/models/caoa.
std::string DefaultModelsDir();
// The shipped segmenter: $CAOA_SEGMENTER when set, else <source
// tree>/models/segmenter/segmenter.json.
std::string DefaultSegmenterPath();

}  // namespace caoa
