// Level-set operations of shapekit::Volume on OpenVDB's tools: CSG, offset, smoothing filters,
// renormalization and morphing, each polling for interruption between its steps.
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/LevelSetFilter.h>
#include <openvdb/tools/LevelSetMorph.h>

#include <algorithm>
#include <cmath>

#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "volume/detail.hpp"

namespace shapekit {

using namespace volume::detail;

Volume Volume::csg(const Volume& a, const Volume& b, CsgOp op) {
  const FloatGrid& ga = a.impl_->floats("level-set CSG");
  const FloatGrid& gb = b.impl_->floats("level-set CSG");
  if (ga.getGridClass() != openvdb::GRID_LEVEL_SET || gb.getGridClass() != openvdb::GRID_LEVEL_SET)
    throw InvalidInput("level-set CSG needs two level sets");
  if (ga.transform() != gb.transform())
    throw InvalidInput("level-set CSG needs both volumes on the same grid (voxel size and origin)");
  auto impl = std::make_unique<Impl>();
  switch (op) {
    case CsgOp::Union: impl->grid = openvdb::tools::csgUnionCopy(ga, gb); break;
    case CsgOp::Intersection: impl->grid = openvdb::tools::csgIntersectionCopy(ga, gb); break;
    case CsgOp::Difference: impl->grid = openvdb::tools::csgDifferenceCopy(ga, gb); break;
  }
  impl->grid->setGridClass(openvdb::GRID_LEVEL_SET);
  return Volume(std::move(impl));
}

void Volume::offset(double distance) {
  require_level_set(impl_->floats("offset"), "offset");
  if (!std::isfinite(distance)) throw InvalidInput("the offset distance must be finite");
  VdbInterrupter interrupter;
  openvdb::tools::LevelSetFilter<FloatGrid> filter(*impl_->grid, &interrupter);
  // OpenVDB's offset loop, one of its half-voxel steps (each re-tracked) per call, the same
  // steps in the same float arithmetic: progress and a poll between two.
  const float step = 0.5f * float(impl_->grid->voxelSize()[0]), total = std::abs(float(distance));
  float done = 0.0f;
  while (total - done > 0.001f * step) {
    const float delta = std::min(total - done, step);
    {
      const ProgressStage stage(double(done) / double(total), double(done + delta) / double(total));
      filter.offset(std::copysign(delta, float(distance)));
    }
    done += delta;
    interruption_point();
  }
}

std::size_t Volume::morph(const Volume& target, double time) {
  FloatGrid& source = impl_->floats("morphing");
  const FloatGrid& goal = target.impl_->floats("morphing");
  require_level_set(source, "morphing");
  require_level_set(goal, "the morph target");
  if (!std::isfinite(time) || time < 0) throw InvalidInput("the morph time must be finite and >= 0");
  if (time == 0) return 0;
  VdbInterrupter interrupter;
  openvdb::tools::LevelSetMorphing<FloatGrid> morphing(source, goal, &interrupter);
  // Near the target the speed phi - phi_target makes phi' = -(phi - phi_target): OpenVDB's CFL
  // step only bounds advection, and a step over 1 time unit overshoots that decay (the surface
  // then oscillates about the target). Steps of at most half a unit keep the approach monotone.
  std::size_t steps = 0;
  for (double t0 = 0; t0 < time;) {
    const double t1 = std::min(time, t0 + 0.5);
    steps += morphing.advect(float(t0), float(t1));
    interruption_point();
    t0 = t1;
  }
  return steps;
}

void Volume::smooth(const std::string& name, int width, int iterations) {
  require_level_set(impl_->floats("smooth"), "smooth");
  if (width < 1) throw InvalidInput("the filter width must be >= 1 voxel");
  if (iterations < 0) throw InvalidInput("iterations must be >= 0");
  using Filter = openvdb::tools::LevelSetFilter<FloatGrid>;
  void (*step)(Filter&, int) = nullptr;
  if (name == "gaussian")
    step = [](Filter& f, int w) { f.gaussian(w); };
  else if (name == "mean")
    step = [](Filter& f, int w) { f.mean(w); };
  else if (name == "median")
    step = [](Filter& f, int w) { f.median(w); };
  else if (name == "mean_curvature")
    step = [](Filter& f, int) { f.meanCurvature(); };
  else if (name == "laplacian")
    step = [](Filter& f, int) { f.laplacian(); };
  else
    throw InvalidInput("filter must be 'gaussian', 'mean', 'median', 'mean_curvature' or 'laplacian', got '" + name +
                       "'");
  VdbInterrupter interrupter;
  Filter filter(*impl_->grid, &interrupter);
  for (int i = 0; i < iterations; ++i) {
    {
      const ProgressStage pass(double(i) / iterations, double(i + 1) / iterations);
      step(filter, width);
    }
    interruption_point();
  }
}

void Volume::renormalize() {
  require_level_set(impl_->floats("renormalize"), "renormalize");
  VdbInterrupter interrupter;
  openvdb::tools::LevelSetTracker<FloatGrid> tracker(*impl_->grid, &interrupter);
  tracker.normalize();
  interruption_point();
}

}  // namespace shapekit
