// `caoa library <kind>`: commands on a CAD library on disk (ShapeNet layout + caoa index). Each
// kind is one entry of LibraryKinds() in library_command.cc: `label` (labels and splits from
// Scan2CAD annotations and ScanNet's scene lists, io/cad_labels.h).
#pragma once

namespace CLI {
class App;
}  // namespace CLI

namespace caoa {

struct CadLabelOptions;

int RunLibrary(int argc, char** argv);  // Dispatches to the kinds.
int RunLibraryLabel(int argc, char** argv);

// `--annotations` and `--scannet-meta`, for every command that lists a library for training or
// data.
void AddCadLabelOptions(CLI::App* app, CadLabelOptions* options);

}  // namespace caoa
