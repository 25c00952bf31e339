#include <autopose/common/triangle_mesh.h>

#include <pcl/conversions.h>

#include <Eigen/Geometry>

namespace autopose {

void
toPolygonMesh (const TriangleMesh& mesh, pcl::PolygonMesh& out)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = verticesToCloud (mesh);
  pcl::toPCLPointCloud2 (*cloud, out.cloud);
  out.polygons.resize (static_cast<std::size_t> (mesh.numFaces ()));
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    auto& poly = out.polygons[static_cast<std::size_t> (f)].vertices;
    poly.resize (3);
    for (int k = 0; k < 3; ++k)
      poly[static_cast<std::size_t> (k)] = static_cast<pcl::index_t> (mesh.faces (f, k));
  }
}

void
fromPolygonMesh (const pcl::PolygonMesh& in, TriangleMesh& mesh)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2 (in.cloud, cloud);
  mesh.vertices.resize (static_cast<Eigen::Index> (cloud.size ()), 3);
  for (std::size_t i = 0; i < cloud.size (); ++i)
    mesh.vertices.row (static_cast<Eigen::Index> (i)) = cloud[i].getVector3fMap ().cast<double> ().transpose ();
  std::size_t triangles = 0;
  for (const auto& poly : in.polygons)
    if (poly.vertices.size () >= 3)
      triangles += poly.vertices.size () - 2;
  mesh.faces.resize (static_cast<Eigen::Index> (triangles), 3);
  Eigen::Index f = 0;
  for (const auto& poly : in.polygons)
    for (std::size_t k = 2; k < poly.vertices.size (); ++k, ++f)
      mesh.faces.row (f) << static_cast<int> (poly.vertices[0]), static_cast<int> (poly.vertices[k - 1]),
          static_cast<int> (poly.vertices[k]);
}

pcl::PointCloud<pcl::PointXYZ>::Ptr
verticesToCloud (const TriangleMesh& mesh)
{
  return pointsToCloud (mesh.vertices);
}

pcl::PointCloud<pcl::PointXYZ>::Ptr
pointsToCloud (const Eigen::MatrixX3d& points)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize (static_cast<std::size_t> (points.rows ()));
  for (Eigen::Index i = 0; i < points.rows (); ++i)
    (*cloud)[static_cast<std::size_t> (i)].getVector3fMap () = points.row (i).transpose ().cast<float> ();
  return cloud;
}

Eigen::MatrixX3d
cloudToPoints (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  Eigen::MatrixX3d points (static_cast<Eigen::Index> (cloud.size ()), 3);
  for (std::size_t i = 0; i < cloud.size (); ++i)
    points.row (static_cast<Eigen::Index> (i)) = cloud[i].getVector3fMap ().cast<double> ().transpose ();
  return points;
}

Eigen::Vector3d
boundingBoxExtent (const Eigen::MatrixX3d& points)
{
  if (points.rows () == 0)
    return Eigen::Vector3d::Zero ();
  return (points.colwise ().maxCoeff () - points.colwise ().minCoeff ()).transpose ();
}

double
surfaceArea (const TriangleMesh& mesh)
{
  double area = 0.0;
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row (mesh.faces (f, 0));
    const Eigen::Vector3d b = mesh.vertices.row (mesh.faces (f, 1));
    const Eigen::Vector3d c = mesh.vertices.row (mesh.faces (f, 2));
    area += 0.5 * (b - a).cross (c - a).norm ();
  }
  return area;
}

void
areaWeightedVertexNormals (const TriangleMesh& mesh, Eigen::MatrixX3d& normals)
{
  normals.setZero (mesh.numVertices (), 3);
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    const Eigen::RowVector3d a = mesh.vertices.row (mesh.faces (f, 0)), b = mesh.vertices.row (mesh.faces (f, 1)),
                             c = mesh.vertices.row (mesh.faces (f, 2));
    const Eigen::RowVector3d n = (b - a).cross (c - a);
    for (int k = 0; k < 3; ++k)
      normals.row (mesh.faces (f, k)) += n;
  }
}

double
signedVolume (const TriangleMesh& mesh)
{
  double volume = 0.0;
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row (mesh.faces (f, 0));
    const Eigen::Vector3d b = mesh.vertices.row (mesh.faces (f, 1));
    const Eigen::Vector3d c = mesh.vertices.row (mesh.faces (f, 2));
    volume += a.dot (b.cross (c)) / 6.0;
  }
  return volume;
}

} // namespace autopose
