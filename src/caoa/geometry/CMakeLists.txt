caoa_add_library(caoa_geometry
  SOURCES types.cc pose.cc sampling.cc knn.cc chamfer.cc primitives.cc normals.cc
          over_segmentation.cc
  DEPS caoa_util Eigen3::Eigen OpenMP::OpenMP_CXX)
# The VTK isosurface, apart so that the readers (and the fuzz build, which finds no VTK) do not
# link VTK.
if(NOT CAOA_BUILD_FUZZERS)
  caoa_add_library(caoa_isosurface SOURCES isosurface.cc DEPS caoa_geometry)
  target_link_libraries(caoa_isosurface PRIVATE VTK::FiltersCore VTK::CommonDataModel
                        VTK::CommonCore)
endif()
caoa_add_test(caoa_geometry_test SOURCES pose_test.cc sampling_test.cc knn_test.cc normals_test.cc
              DEPS caoa_geometry)
