find_package(PNG REQUIRED)

caoa_add_library(caoa_render
  SOURCES color.cc image.cc draw.cc font.cc montage.cc raster.cc plot.cc
  DEPS caoa_geometry PNG::PNG)

caoa_add_test(caoa_render_test
  SOURCES image_test.cc draw_test.cc raster_test.cc plot_test.cc
  DEPS caoa_render)

# Renders a demo scene, charts and a montage into a folder, and times a large mesh.
add_executable(caoa_render_demo render_demo.cc)
target_link_libraries(caoa_render_demo PRIVATE caoa_render)
