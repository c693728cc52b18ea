// Where `caoa align`, `caoa demo`, `caoa benchmark` and `caoa segment` (and the Python module)
// find the weights and the segmenter shipped under models/ when not told otherwise.
//
// The search, first match wins:
//   1. $CAOA_MODELS (weights folder) / $CAOA_SEGMENTER (segmenter file) when set: then only it.
//   2. An installed caoa: for code loaded from a shared object (the Python module in
//      <prefix>/lib/python3/dist-packages) the share/caoa/models of that file's folder's parents,
//      one to three levels up; then <folder of the running binary>/../share/caoa/models.
//   3. The source tree this binary was built from: <source>/models.
// The weights are <models>/caoa, the segmenter <models>/segmenter/segmenter.json.
#pragma once

#include <string>
#include <vector>

namespace caoa {

// Every place searched for the shipped weights folder, in order (existing or not).
std::vector<std::string> ModelsDirCandidates();
// Every place searched for the shipped segmenter file, in order (existing or not).
std::vector<std::string> SegmenterCandidates();

// The first candidate that exists, "" when none does (a default for --models / --segmenter
// that never throws, so that --help and an explicit --models work without shipped models).
std::string FindModelsDir();
std::string FindSegmenterPath();

// As Find*, but an InputError naming every place searched when none exists.
std::string DefaultModelsDir();
std::string DefaultSegmenterPath();

// The learned segmenter's file name beside the rule segmenter's segmenter.json.
constexpr char kLearnedSegmenterFile[] = "learned.pt";

// --segmenter NAME: "rules" the shipped rule segmenter (segmenter.json), "learned" the shipped
// learned one (learned.pt beside it; InputError when absent), "" the learned one when shipped,
// else the rule one; anything else is a model file's path, returned as it is.
std::string ResolveSegmenterName(const std::string& name);

}  // namespace caoa
