# GoogleTest tests of the public shapekit::core C++ API, built against the installed CMake
# package the way a consumer builds (tests/test_cpp_consumer.py configures, builds and runs them):
#   cmake -S tests/cpp -B build/cpp_tests -DCMAKE_PREFIX_PATH=<site-packages>/shapekit
#   cmake --build build/cpp_tests && ctest --test-dir build/cpp_tests
cmake_minimum_required(VERSION 3.20)
project(shapekit_cpp_tests LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(shapekit CONFIG REQUIRED)
find_package(GTest CONFIG REQUIRED)  # Debian: libgtest-dev

file(GLOB SHAPEKIT_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
add_executable(shapekit_core_tests ${SHAPEKIT_TEST_SOURCES})
target_link_libraries(shapekit_core_tests PRIVATE shapekit::core GTest::gtest_main)
target_compile_options(shapekit_core_tests PRIVATE -Wall -Wextra)
# The version the CMake package states, to compare with the one the library reports.
target_compile_definitions(shapekit_core_tests PRIVATE SHAPEKIT_PACKAGE_VERSION="${shapekit_VERSION}")

enable_testing()
include(GoogleTest)
gtest_discover_tests(shapekit_core_tests)
