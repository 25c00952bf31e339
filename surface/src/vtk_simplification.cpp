// VTK's maintained simplifiers behind TriangleMesh: quadric edge collapse (vtkQuadricDecimation)
// and quadric voxel clustering (vtkQuadricClustering), with the conversions both ways.
#include <autopose/common/exceptions.h>
#include <autopose/surface/vtk_simplification.h>

#include <vtkCellArray.h>
#include <vtkCleanPolyData.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkQuadricClustering.h>
#include <vtkQuadricDecimation.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace autopose {

namespace {

vtkSmartPointer<vtkPolyData>
toPolyData (const TriangleMesh& mesh)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble ();
  points->SetNumberOfPoints (mesh.numVertices ());
  for (Eigen::Index i = 0; i < mesh.numVertices (); ++i)
    points->SetPoint (i, mesh.vertices (i, 0), mesh.vertices (i, 1), mesh.vertices (i, 2));
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact (mesh.numFaces (), 3 * mesh.numFaces ());
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    const vtkIdType ids[3] = {mesh.faces (f, 0), mesh.faces (f, 1), mesh.faces (f, 2)};
    polys->InsertNextCell (3, ids);
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New ();
  poly->SetPoints (points);
  poly->SetPolys (polys);
  return poly;
}

// Triangles of a VTK output with their points; unreferenced points dropped, triangles whose
// corners coincide (clustering can make them) left out.
TriangleMesh
fromPolyData (vtkPolyData* poly)
{
  TriangleMesh out;
  std::vector<int> remap (static_cast<std::size_t> (poly->GetNumberOfPoints ()), -1);
  std::vector<std::array<int, 3>> faces;
  faces.reserve (static_cast<std::size_t> (poly->GetNumberOfPolys ()));
  int nv = 0;
  vtkCellArray* polys = poly->GetPolys ();
  vtkNew<vtkIdList> cell;
  for (polys->InitTraversal (); polys->GetNextCell (cell);) {
    if (cell->GetNumberOfIds () != 3)
      continue;
    const std::array<vtkIdType, 3> id{{cell->GetId (0), cell->GetId (1), cell->GetId (2)}};
    if (id[0] == id[1] || id[1] == id[2] || id[0] == id[2])
      continue;
    std::array<int, 3> f;
    for (int k = 0; k < 3; ++k) {
      int& r = remap[static_cast<std::size_t> (id[k])];
      if (r < 0)
        r = nv++;
      f[k] = r;
    }
    faces.push_back (f);
  }
  out.vertices.resize (nv, 3);
  for (std::size_t p = 0; p < remap.size (); ++p)
    if (remap[p] >= 0) {
      double x[3];
      poly->GetPoint (static_cast<vtkIdType> (p), x);
      out.vertices.row (remap[p]) << x[0], x[1], x[2];
    }
  out.faces.resize (static_cast<Eigen::Index> (faces.size ()), 3);
  for (std::size_t f = 0; f < faces.size (); ++f)
    out.faces.row (static_cast<Eigen::Index> (f)) << faces[f][0], faces[f][1], faces[f][2];
  return out;
}

} // namespace

TriangleMesh
decimateWithVtk (const TriangleMesh& mesh, int target_faces)
{
  if (mesh.empty ())
    throw InputError ("[autopose::decimateWithVtk] the mesh is empty");
  if (target_faces < 8)
    throw InputError ("[autopose::decimateWithVtk] target_faces = " + std::to_string (target_faces) +
                      ": a closed mesh needs at least 8 triangles");
  if (mesh.numFaces () <= target_faces)
    return mesh;
  vtkNew<vtkQuadricDecimation> decimate;
  decimate->SetInputData (toPolyData (mesh));
  // VTK removes this fraction of the triangles (it may stop short when no collapse is allowed).
  decimate->SetTargetReduction (1.0 - static_cast<double> (target_faces) / static_cast<double> (mesh.numFaces ()));
  // Volume preservation (Lindstrom and Turk) keeps thin limbs from shrinking inwards.
  decimate->VolumePreservationOn ();
  decimate->AttributeErrorMetricOff ();
  decimate->Update ();
  return fromPolyData (decimate->GetOutput ());
}

TriangleMesh
clusterWithVtk (const TriangleMesh& mesh, double cell_size)
{
  if (mesh.empty ())
    throw InputError ("[autopose::clusterWithVtk] the mesh is empty");
  if (!(cell_size > 0.0))
    throw InputError ("[autopose::clusterWithVtk] the cell size must be > 0 (got " + std::to_string (cell_size) + ")");
  const Eigen::Vector3d extent = mesh.vertices.colwise ().maxCoeff () - mesh.vertices.colwise ().minCoeff ();
  vtkNew<vtkQuadricClustering> cluster;
  cluster->SetInputData (toPolyData (mesh));
  cluster->SetNumberOfXDivisions (std::max (1, static_cast<int> (std::ceil (extent.x () / cell_size))));
  cluster->SetNumberOfYDivisions (std::max (1, static_cast<int> (std::ceil (extent.y () / cell_size))));
  cluster->SetNumberOfZDivisions (std::max (1, static_cast<int> (std::ceil (extent.z () / cell_size))));
  cluster->UseInputPointsOff ();
  cluster->UseInternalTrianglesOff ();
  cluster->Update ();
  return fromPolyData (cluster->GetOutput ());
}

} // namespace autopose
