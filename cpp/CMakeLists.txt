# Targets:
#   shapekit_core  (shapekit::core)  the C++ library: public headers in include/shapekit
#   shapekit_cgal  (shapekit::cgal)  the CGAL code. CGAL's Nef and Polygon Mesh Processing
#                                    packages are GPL-3.0-or-later, so they stay in this
#                                    target and its own extension module, never in core.
#   _core, _cgal                     the Python extension modules

# Warnings for shapekit's own code. The libraries' headers come in through imported targets,
# so they are -isystem and do not warn. -Wmaybe-uninitialized stays a warning under -Werror: at
# -O3 GCC reports it from inlined library templates (OpenMesh's VectorT default constructor),
# which no change to shapekit's code can silence.
function(shapekit_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra
                         "$<$<BOOL:${SHAPEKIT_WERROR}>:-Werror;-Wno-error=maybe-uninitialized>")
endfunction()

# New areas add a header/source pair and a binding file; the globs pick them up. An area made of
# several sources keeps them in its own folder of src/ (io/, pointcloud/, poisson/, rays/, render/, topology/, volume/).
file(GLOB_RECURSE SHAPEKIT_CORE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
# The CGAL code mirrors that in cgal/ and bindings/cgal/.
file(GLOB SHAPEKIT_CGAL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cgal/*.cpp")
file(GLOB SHAPEKIT_BINDING_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp")
file(GLOB SHAPEKIT_CGAL_BINDING_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bindings/cgal/*.cpp")

add_library(shapekit_core SHARED ${SHAPEKIT_CORE_SOURCES})
shapekit_stamp_version("${CMAKE_CURRENT_SOURCE_DIR}/src/build_info.cpp")
add_library(shapekit::core ALIAS shapekit_core)
shapekit_warnings(shapekit_core)
set_target_properties(shapekit_core PROPERTIES EXPORT_NAME core OUTPUT_NAME shapekit_core)
target_include_directories(shapekit_core PUBLIC
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
  "$<INSTALL_INTERFACE:${SHAPEKIT_INSTALL_INCLUDEDIR}>")
# The core's private headers are included by their path below src/ ("rays/scene.hpp").
target_include_directories(shapekit_core PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_compile_definitions(shapekit_core PUBLIC _USE_MATH_DEFINES)
target_link_libraries(shapekit_core
  PUBLIC OpenMeshCore OpenMeshTools TBB::tbb
  PRIVATE embree OpenVDB::openvdb shapekit_opensubdiv shapekit_nanoflann Eigen3::Eigen)

set(SHAPEKIT_LIBRARIES shapekit_core)
set(SHAPEKIT_MODULES _core)
if(SHAPEKIT_WITH_CGAL)
  find_package(CGAL CONFIG REQUIRED)
  add_library(shapekit_cgal SHARED ${SHAPEKIT_CGAL_SOURCES})
  add_library(shapekit::cgal ALIAS shapekit_cgal)
  shapekit_warnings(shapekit_cgal)
  # RUNPATH is not inherited: the CGAL library finds the core beside itself.
  set_target_properties(shapekit_cgal PROPERTIES EXPORT_NAME cgal OUTPUT_NAME shapekit_cgal INSTALL_RPATH "$ORIGIN")
  target_link_libraries(shapekit_cgal PUBLIC shapekit_core PRIVATE CGAL::CGAL)
  # The core's private helpers (splitmix.hpp) serve the CGAL sources too.
  target_include_directories(shapekit_cgal PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
  # Eigen (found with the dependencies) is CGAL's sparse solver: Poisson reconstruction and the
  # fairing of filled holes need it.
  include(CGAL_Eigen3_support)
  target_link_libraries(shapekit_cgal PRIVATE CGAL::Eigen3_support)
  # Parallel self-intersection tests (CGAL::Parallel_tag) on the TBB the core links.
  target_compile_definitions(shapekit_cgal PRIVATE CGAL_LINKED_WITH_TBB)
  list(APPEND SHAPEKIT_LIBRARIES shapekit_cgal)
  list(APPEND SHAPEKIT_MODULES _cgal)
endif()

if(SKBUILD)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  # NO_EXTRAS: no LTO, which would turn every small rebuild into a whole-program link.
  pybind11_add_module(_core NO_EXTRAS ${SHAPEKIT_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE shapekit_core)
  if(SHAPEKIT_WITH_CGAL)
    pybind11_add_module(_cgal NO_EXTRAS ${SHAPEKIT_CGAL_BINDING_SOURCES})
    target_link_libraries(_cgal PRIVATE shapekit_cgal)
  endif()
  foreach(module ${SHAPEKIT_MODULES})
    target_include_directories(${module} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/bindings")
    shapekit_warnings(${module})
    set_target_properties(${module} PROPERTIES
      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
      INSTALL_RPATH "$ORIGIN/lib")
  endforeach()
  install(TARGETS ${SHAPEKIT_MODULES} LIBRARY DESTINATION ${SHAPEKIT_INSTALL_ROOT})
endif()

include(CMakePackageConfigHelpers)
install(TARGETS ${SHAPEKIT_LIBRARIES} EXPORT shapekitTargets
  LIBRARY DESTINATION ${SHAPEKIT_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${SHAPEKIT_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${SHAPEKIT_INSTALL_INCLUDEDIR})
# The headers of the CGAL code (declared in include/shapekit, defined in cgal/) only with it.
if(SHAPEKIT_WITH_CGAL)
  install(DIRECTORY include/shapekit DESTINATION ${SHAPEKIT_INSTALL_INCLUDEDIR})
else()
  install(DIRECTORY include/shapekit DESTINATION ${SHAPEKIT_INSTALL_INCLUDEDIR}
    PATTERN csg.hpp EXCLUDE PATTERN reconstruction.hpp EXCLUDE PATTERN remeshing.hpp EXCLUDE)
endif()
install(EXPORT shapekitTargets NAMESPACE shapekit:: DESTINATION ${SHAPEKIT_INSTALL_CMAKEDIR})
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/shapekitConfig.cmake.in"
  "${CMAKE_CURRENT_BINARY_DIR}/shapekitConfig.cmake"
  INSTALL_DESTINATION ${SHAPEKIT_INSTALL_CMAKEDIR})
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/shapekitConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/shapekitConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/shapekitConfigVersion.cmake"
  "${PROJECT_SOURCE_DIR}/cmake/shapekit_dependencies.cmake"
  DESTINATION ${SHAPEKIT_INSTALL_CMAKEDIR})
