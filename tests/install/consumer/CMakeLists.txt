# A project outside caoa that uses an installed caoa (tests/install/run_install_test.sh):
# find_package(caoa), one library (caoa::io, with geometry and util behind it), one program.
cmake_minimum_required(VERSION 3.20)
project(caoa_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(caoa 0.1 REQUIRED)
message(STATUS "caoa ${caoa_VERSION}: models in ${caoa_MODELS_DIR}")

add_executable(caoa_consumer main.cc)
target_link_libraries(caoa_consumer PRIVATE caoa::io)
target_compile_definitions(caoa_consumer PRIVATE CAOA_INSTALLED_MODELS="${caoa_MODELS_DIR}")
