// Uses the installed headers and libraries: loads nothing from the source tree.
#include <autopose/common/mesh_validation.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/surface/mesh_sampling.h>

#include <cstdio>

// Eigen picks its allocator per translation unit, and under ASan it would pick its hand-made
// aligned malloc while the libraries use plain malloc: the exported targets must say which.
#if defined(__SANITIZE_ADDRESS__) && !EIGEN_MALLOC_ALREADY_ALIGNED
#error "autopose's exported targets did not define EIGEN_MALLOC_ALREADY_ALIGNED=1 for an ASan build"
#endif

int
main ()
{
  autopose::TriangleMesh tet;
  tet.vertices.resize (4, 3);
  tet.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  tet.faces.resize (4, 3);
  tet.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const autopose::MeshValidationReport report = autopose::validateMesh (tet);
  if (!report.isValidTemplate () || report.genus != 0) {
    std::fprintf (stderr, "downstream: the tetrahedron should be a valid genus-0 template\n");
    return 1;
  }
  const autopose::MeshSamples samples = autopose::sampleMeshUniform (tet, 100, 7);
  if (samples.points.rows () != 100) {
    std::fprintf (stderr, "downstream: expected 100 samples, got %ld\n", static_cast<long> (samples.points.rows ()));
    return 1;
  }
  std::printf ("downstream: autopose::common and autopose::surface work from the installed tree\n");
  return 0;
}
