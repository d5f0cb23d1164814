# The C++ core built with AddressSanitizer and UndefinedBehaviorSanitizer, linked into one
# driver that replays mesh files and generated corruptions of them through the readers and runs
# the core operations on whatever parses (see driver.cpp). `make sanitize` configures, builds
# and runs it; it is a separate build, never installed.
cmake_minimum_required(VERSION 3.20)
project(shapekit_sanitize LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  # -O1 keeps the sanitizers' reports exact while compiling and running at a usable speed.
  set(CMAKE_BUILD_TYPE Sanitize)
endif()
set(SHAPEKIT_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g -O1)

get_filename_component(SHAPEKIT_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
list(APPEND CMAKE_MODULE_PATH "${SHAPEKIT_ROOT}/cmake")
include(shapekit_dependencies)
include(shapekit_version)

file(GLOB_RECURSE SHAPEKIT_CORE_SOURCES CONFIGURE_DEPENDS "${SHAPEKIT_ROOT}/cpp/src/*.cpp")
add_library(shapekit_core_sanitized STATIC ${SHAPEKIT_CORE_SOURCES})
shapekit_stamp_version("${SHAPEKIT_ROOT}/cpp/src/build_info.cpp")
target_include_directories(shapekit_core_sanitized PUBLIC "${SHAPEKIT_ROOT}/cpp/include")
target_include_directories(shapekit_core_sanitized PRIVATE "${SHAPEKIT_ROOT}/cpp/src")
target_compile_definitions(shapekit_core_sanitized PUBLIC _USE_MATH_DEFINES)
target_compile_options(shapekit_core_sanitized PUBLIC ${SHAPEKIT_SANITIZE_FLAGS})
target_link_options(shapekit_core_sanitized PUBLIC -fsanitize=address,undefined)
target_link_libraries(shapekit_core_sanitized
  PUBLIC OpenMeshCore OpenMeshTools TBB::tbb embree OpenVDB::openvdb shapekit_opensubdiv shapekit_nanoflann Eigen3::Eigen)

add_executable(sanitize_driver driver.cpp)
target_link_libraries(sanitize_driver PRIVATE shapekit_core_sanitized)
