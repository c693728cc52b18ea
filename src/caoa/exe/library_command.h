// `caoa library <kind>`: commands on a CAD library on disk (ShapeNet layout + caoa index). Each
// kind is one entry of LibraryKinds() in library_command.cc: `label` (labels and splits from
// Scan2CAD annotations and ScanNet's scene lists, io/cad_labels.h), `import-vox` (the real Scan2CAD
// pool's distance fields meshed into a library) and `mesh-error` (pipeline/vox_pool.h).
#pragma once

namespace CLI {
class App;
}  // namespace CLI

namespace caoa {

struct CadLabelOptions;

int RunLibrary(int argc, char** argv);  // Dispatches to the kinds.
int RunLibraryLabel(int argc, char** argv);
int RunLibraryImportVox(int argc, char** argv);
int RunLibraryMeshError(int argc, char** argv);

// `--annotations` and `--scannet-meta`, for every command that lists a library for training or
// data.
void AddCadLabelOptions(CLI::App* app, CadLabelOptions* options);

}  // namespace caoa
