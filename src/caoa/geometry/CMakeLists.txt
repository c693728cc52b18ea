caoa_add_library(caoa_geometry
  SOURCES types.cc pose.cc sampling.cc knn.cc chamfer.cc primitives.cc normals.cc
  DEPS caoa_util Eigen3::Eigen OpenMP::OpenMP_CXX)
caoa_add_test(caoa_geometry_test SOURCES pose_test.cc sampling_test.cc knn_test.cc normals_test.cc
              DEPS caoa_geometry)
