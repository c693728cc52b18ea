// Uses an installed caoa through its headers and caoa::io: writes a PLY mesh and reads it back,
// converts a 9-DoF pose to its matrix and back, checks that a malformed PLY is an InputError
// naming the file, and that caoaConfig.cmake's caoa_MODELS_DIR holds the shipped weights.
// Prints one line per check; exit 0 only when all pass.
#include <cmath>
#include <cstdio>
#include <string>

#include "caoa/geometry/pose.h"
#include "caoa/io/ply.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/version.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: caoa_consumer WORK_DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  int failures = 0;
  auto check = [&failures](bool ok, const std::string& what) {
    std::printf("%s %s\n", ok ? "ok" : "FAILED", what.c_str());
    if (!ok) ++failures;
  };

  caoa::TriangleMesh tetra;
  tetra.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetra.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const std::string ply = caoa::JoinPaths(dir, "tetra.ply");
  caoa::WritePlyMesh(ply, tetra);
  const caoa::TriangleMesh read = caoa::ReadPlyMesh(ply);
  check(read.NumVertices() == 4 && read.NumFaces() == 4 && read.vertices[3].z() == 1.0,
        "PLY written and read back: " + std::to_string(read.NumVertices()) + " vertices, " +
            std::to_string(read.NumFaces()) + " faces");

  const caoa::Pose9 pose = caoa::Pose9::FromWxyz(Eigen::Vector3d(1, 2, 3), {0.9, 0.1, -0.3, 0.2},
                                                 Eigen::Vector3d(0.5, 1.5, 2.0));
  const caoa::Pose9 back = caoa::Pose9::FromMatrix(pose.Matrix());
  const double error = (back.Matrix() - pose.Matrix()).cwiseAbs().maxCoeff();
  char text[64];
  std::snprintf(text, sizeof(text), "%.2g", error);
  check(error < 1e-12, std::string("Pose9 -> matrix -> Pose9, largest difference ") + text);

  const std::string bad = caoa::JoinPaths(dir, "bad.ply");
  caoa::WriteFileAtomic(bad, "ply\nformat ascii 1.0\nelement vertex 2\nend_header\n");
  std::string message;
  try {
    caoa::ReadPlyMesh(bad);
  } catch (const caoa::InputError& error) {
    message = error.what();
  }
  check(message.find("bad.ply") != std::string::npos, "malformed PLY: " + message);

  const std::string manifest = std::string(CAOA_INSTALLED_MODELS) + "/caoa/manifest.json";
  check(caoa::FileExists(manifest),
        std::string("caoa ") + CAOA_VERSION + ", shipped weights in " + CAOA_INSTALLED_MODELS);
  return failures == 0 ? 0 : 1;
}
