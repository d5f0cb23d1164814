# shapekit's version, written only here. The top-level project() takes it, scikit-build-core
# reads it from this file for the wheel's metadata (pyproject.toml), and the core reports it
# through shapekit::version(), which shapekit.__version__ returns.
set(SHAPEKIT_VERSION 0.1.0)

# Compiles the version into `source` (cpp/src/build_info.cpp) as SHAPEKIT_VERSION; only that
# file recompiles when the version changes.
function(shapekit_stamp_version source)
  set_property(SOURCE "${source}" APPEND PROPERTY COMPILE_DEFINITIONS "SHAPEKIT_VERSION=\"${SHAPEKIT_VERSION}\"")
endfunction()
