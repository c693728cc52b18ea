// Manifests: the JSON record written next to an output (a trained model, a dataset shard, a
// world, a run's summary) that says what it holds and how it was made. They are built as nlohmann
// JSON values, never by string concatenation, and written by WriteManifest, so that every manifest
// has the same layout. Include only from .cc files: nlohmann/json.hpp is a large header.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace caoa {

// `program` followed by argv[0], ..., argv[argc - 1], separated by spaces: the command line a
// manifest records (e.g. CommandLine("./build/caoa train", argc, argv) in a `caoa train` kind).
std::string CommandLine(const std::string& program, int argc, const char* const* argv);

// {"caoa_version": ..., "command": command}: the provenance of a trained model's manifest.
nlohmann::json ManifestProvenance(const std::string& command);

// Writes `manifest` atomically, indented by one space per level, with a final newline.
void WriteManifest(const std::string& path, const nlohmann::json& manifest);

}  // namespace caoa
