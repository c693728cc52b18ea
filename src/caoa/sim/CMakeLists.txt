file(GLOB CAOA_SIM_SCANNER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/scanner*.cc)
list(FILTER CAOA_SIM_SCANNER_SOURCES EXCLUDE REGEX "_test\\.cc$")
file(GLOB CAOA_SIM_SCANNER_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/scanner*_test.cc)

find_package(Open3D REQUIRED)
# caoa_sim links Open3D publicly: make the imported target visible to the folders that link
# caoa_sim (exe) without calling find_package(Open3D) themselves.
get_target_property(CAOA_OPEN3D_GLOBAL Open3D::Open3D IMPORTED_GLOBAL)
if(NOT CAOA_OPEN3D_GLOBAL)
  set_target_properties(Open3D::Open3D PROPERTIES IMPORTED_GLOBAL TRUE)
endif()
caoa_add_library(caoa_sim
  SOURCES cad_library.cc cad_shapes.cc room.cc world.cc demo_world.cc ${CAOA_SIM_SCANNER_SOURCES}
  DEPS caoa_io Open3D::Open3D)
# The CAD generators by furniture family (cad_shapes_chair.cc, ...) beside cad_shapes.cc.
file(GLOB CAOA_SIM_CAD_SHAPE_FAMILIES ${CMAKE_CURRENT_SOURCE_DIR}/cad_shapes_*.cc)
list(FILTER CAOA_SIM_CAD_SHAPE_FAMILIES EXCLUDE REGEX "_test\\.cc$")
target_sources(caoa_sim PRIVATE ${CAOA_SIM_CAD_SHAPE_FAMILIES})
# The `caoa simulate` job and its PNGs of a world: a layer above the simulator, the renderer and
# the annotation statistics, so that the simulator itself (linked by the dataset builders and
# `caoa benchmark`) links neither render nor eval.
caoa_add_library(caoa_simulate SOURCES simulate_job.cc world_pictures.cc
                 DEPS caoa_sim caoa_eval caoa_render)
caoa_add_test(caoa_sim_test
  SOURCES cad_library_test.cc room_test.cc world_test.cc demo_world_test.cc
          malformed_cad_library_test.cc
          ${CAOA_SIM_SCANNER_TESTS}
  DEPS caoa_sim caoa_eval TIMEOUT 900)
