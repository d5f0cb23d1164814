#pragma once
// Private helper shared by curves.cpp and surfaces.cpp: the check that a flat array of basis
// matrices, control points or knots is finite.
#include <cmath>
#include <cstddef>
#include <string>

#include "shapekit/error.hpp"

namespace shapekit::detail {

// Throws InvalidInput naming `what`, the first non-finite of the n values and its flat index.
inline void validate_values(const double* values, std::size_t n, const char* what) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(values[i]))
      throw InvalidInput(std::string(what) + " has a non-finite value " + std::to_string(values[i]) +
                         " at flat index " + std::to_string(i));
}

}  // namespace shapekit::detail
