// `caoa train segmenter`, `caoa segment` and `caoa eval-segmenter`: the built-in instance segmenter (segment/segment.h).
#pragma once

namespace caoa {

int RunTrainSegmenter(int argc, char** argv);
int RunSegment(int argc, char** argv);
// `caoa eval-segmenter`: a segmenter model scored on an annotated world (EvaluateSegmenter).
int RunEvalSegmenter(int argc, char** argv);

}  // namespace caoa
