#pragma once
// Shared by the extremity tests: the poseable default template and its 20,000 samples (seed 42, as
// autopose_benchmark_correspondence samples it), built once per test executable.
#include <autopose/simulation/poseable_template.h>
#include <autopose/surface/mesh_sampling.h>

namespace autopose {
namespace test {

struct TemplateSetup
{
  PoseableTemplate pt = PoseableTemplate::fromDefaultTemplate ();
  MeshSamples samples;
  double height = 0.0;
  TemplateSetup ()
  {
    samples = sampleMeshUniform (pt.restMesh (), 20000, 42);
    height = pt.restMesh ().vertices.col (1).maxCoeff () - pt.restMesh ().vertices.col (1).minCoeff ();
  }
};

inline const TemplateSetup&
setup ()
{
  static const TemplateSetup s;
  return s;
}

} // namespace test
} // namespace autopose
