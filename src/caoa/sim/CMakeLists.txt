file(GLOB CAOA_SIM_SCANNER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/scanner*.cc)
list(FILTER CAOA_SIM_SCANNER_SOURCES EXCLUDE REGEX "_test\\.cc$")
file(GLOB CAOA_SIM_SCANNER_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/scanner*_test.cc)

find_package(Open3D REQUIRED)
# Make the imported target visible to the other folders that use Open3D in their .cc files
# (baseline) without calling find_package(Open3D) themselves.
get_target_property(CAOA_OPEN3D_GLOBAL Open3D::Open3D IMPORTED_GLOBAL)
if(NOT CAOA_OPEN3D_GLOBAL)
  set_target_properties(Open3D::Open3D PROPERTIES IMPORTED_GLOBAL TRUE)
endif()
caoa_add_library(caoa_sim
  SOURCES cad_generator.cc cad_shapes.cc room.cc world.cc twin_world.cc runtime_world.cc demo_world.cc
          ${CAOA_SIM_SCANNER_SOURCES} synthetic_dataset.cc sn_indoor.cc synthetic_builder.cc
  DEPS caoa_dataset)
# Only scanner_depth.cc and scanner_fusion.cc include Open3D.
target_link_libraries(caoa_sim PRIVATE Open3D::Open3D)
# The CAD generators by furniture family (cad_shapes_chair.cc, ...) beside cad_shapes.cc.
file(GLOB CAOA_SIM_CAD_SHAPE_FAMILIES ${CMAKE_CURRENT_SOURCE_DIR}/cad_shapes_*.cc)
list(FILTER CAOA_SIM_CAD_SHAPE_FAMILIES EXCLUDE REGEX "_test\\.cc$")
target_sources(caoa_sim PRIVATE ${CAOA_SIM_CAD_SHAPE_FAMILIES})
# The `caoa simulate` job and its PNGs of a world: a layer above the simulator, the renderer and
# the annotation statistics, so that the simulator itself (linked by `caoa benchmark` for its
# runtime worlds, by `caoa demo` and by tests) links neither render nor eval.
caoa_add_library(caoa_simulate SOURCES simulate_job.cc world_pictures.cc
                 DEPS caoa_sim caoa_eval caoa_render)
caoa_add_test(caoa_sim_test
  SOURCES cad_generator_test.cc room_test.cc world_test.cc ${CAOA_SIM_SCANNER_TESTS}
          synthetic_dataset_test.cc sn_indoor_test.cc synthetic_builder_test.cc
          runtime_world_test.cc demo_world_test.cc
  DEPS caoa_sim caoa_eval TIMEOUT 900)
# The ScanNet twin world (twin_world.h): its own test binary, with one real-data test.
caoa_add_test(caoa_twin_world_test SOURCES twin_world_test.cc DEPS caoa_simulate TIMEOUT 300)
