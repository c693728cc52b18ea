caoa_add_library(caoa_io
  SOURCES json.cc ply.cc obj.cc scannet.cc scan2cad.cc categories.cc instance_masks.cc
          prediction_csv.cc cad_library.cc vox.cc cad_labels.cc npy.cc scannet_points.cc
  DEPS caoa_geometry nlohmann_json::nlohmann_json)
caoa_add_test(caoa_io_test
  SOURCES ply_test.cc obj_test.cc scannet_test.cc scan2cad_test.cc instance_masks_test.cc
          prediction_csv_test.cc malformed_corpus_test.cc cad_library_test.cc
          malformed_cad_library_test.cc vox_test.cc cad_labels_test.cc scannet_points_test.cc
  DEPS caoa_io)
# The pool's distance fields as meshes (VTK isosurface): apart from caoa_io for the fuzz build.
if(NOT CAOA_BUILD_FUZZERS)
  caoa_add_library(caoa_vox_mesh SOURCES vox_mesh.cc DEPS caoa_io caoa_isosurface)
  caoa_add_test(caoa_vox_mesh_test SOURCES vox_mesh_test.cc DEPS caoa_vox_mesh)
endif()
