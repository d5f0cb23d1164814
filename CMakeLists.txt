cmake_minimum_required(VERSION 3.20)
include("${CMAKE_CURRENT_SOURCE_DIR}/cmake/shapekit_version.cmake")
project(shapekit VERSION ${SHAPEKIT_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

# OFF: no shapekit::cgal target and no shapekit._cgal module, so nothing links CGAL's
# GPL-3.0-or-later packages and the wheel is Apache-2.0 only; what needs CGAL then raises
# shapekit.errors.CGALUnavailableError.
option(SHAPEKIT_WITH_CGAL "Build the CGAL code (shapekit::cgal, shapekit._cgal; GPL-3.0-or-later)" ON)
option(SHAPEKIT_WERROR "Treat compiler warnings in shapekit's own code as errors (CI turns this on)" OFF)
# ON: every shapekit target (core, CGAL code, extension modules) compiled and linked with
# AddressSanitizer and UndefinedBehaviorSanitizer at -O1 (`make fuzz SANITIZE=1` builds the
# package so into its own build dir). The interpreter is not instrumented: the ASan runtime must
# be preloaded (LD_PRELOAD) into the Python process that imports such a build.
option(SHAPEKIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (for make fuzz SANITIZE=1)" OFF)
if(SHAPEKIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(shapekit_dependencies)

# Inside a wheel every path is relative to site-packages, so everything lives under shapekit/.
if(SKBUILD)
  set(SHAPEKIT_INSTALL_ROOT shapekit)
else()
  set(SHAPEKIT_INSTALL_ROOT .)
endif()
set(SHAPEKIT_INSTALL_LIBDIR "${SHAPEKIT_INSTALL_ROOT}/lib")
set(SHAPEKIT_INSTALL_INCLUDEDIR "${SHAPEKIT_INSTALL_ROOT}/include")
set(SHAPEKIT_INSTALL_CMAKEDIR "${SHAPEKIT_INSTALL_LIBDIR}/cmake/shapekit")

add_subdirectory(cpp)
