#include <autopose/common/exceptions.h>
#include <autopose/simulation/depth_camera.h>

#include <algorithm>
#include <limits>
#include <cmath>
#include <sstream>

namespace autopose {

DepthCamera
DepthCamera::lookingAt (const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up,
                        int width, int height, double hfov_deg, double vfov_deg)
{
  if (width <= 0 || height <= 0) {
    std::ostringstream msg;
    msg << "DepthCamera: the image size must be positive (got " << width << " x " << height << ")";
    throw InputError (msg.str ());
  }
  if (!(hfov_deg > 0.0 && hfov_deg < 180.0 && vfov_deg > 0.0 && vfov_deg < 180.0)) {
    std::ostringstream msg;
    msg << "DepthCamera: the field of view must be in (0, 180) degrees (got " << hfov_deg << " x " << vfov_deg << ")";
    throw InputError (msg.str ());
  }
  const Eigen::Vector3d forward = target - eye;
  if (!(forward.norm () > 0.0))
    throw InputError ("DepthCamera: the camera centre and its target are the same point");
  const Eigen::Vector3d z = forward.normalized ();
  const Eigen::Vector3d right = z.cross (up);
  if (!(right.norm () > 1e-9 * up.norm ()) || !(up.norm () > 0.0))
    throw InputError ("DepthCamera: the up direction is zero or parallel to the viewing direction");
  const Eigen::Vector3d x = right.normalized ();
  const Eigen::Vector3d y = z.cross (x);  // image rows go down
  DepthCamera cam;
  cam.width = width;
  cam.height = height;
  const double pi = 3.14159265358979323846;
  cam.fx = 0.5 * width / std::tan (0.5 * hfov_deg * pi / 180.0);
  cam.fy = 0.5 * height / std::tan (0.5 * vfov_deg * pi / 180.0);
  cam.cx = 0.5 * width;
  cam.cy = 0.5 * height;
  Eigen::Matrix3d r;
  r.col (0) = x;
  r.col (1) = y;
  r.col (2) = z;
  cam.camera_to_world = Eigen::Isometry3d::Identity ();
  cam.camera_to_world.linear () = r;
  cam.camera_to_world.translation () = eye;
  return cam;
}

Eigen::Vector3d
DepthCamera::rayDirection (double u, double v) const
{
  return (camera_to_world.linear () * Eigen::Vector3d ((u - cx) / fx, (v - cy) / fy, 1.0)).normalized ();
}

DepthImage
renderDepth (const TriangleMesh& mesh, const DepthCamera& camera)
{
  DepthImage img;
  img.width = camera.width;
  img.height = camera.height;
  const std::size_t n = static_cast<std::size_t> (camera.width) * static_cast<std::size_t> (camera.height);
  img.depth.assign (n, 0.0);
  img.face.assign (n, -1);
  img.barycentric.assign (n, Eigen::Vector3d::Zero ());
  std::vector<unsigned char> back (n, 0);
  std::vector<double> zbuf (n, std::numeric_limits<double>::infinity ());

  // Vertices in camera coordinates.
  const Eigen::Isometry3d world_to_camera = camera.camera_to_world.inverse ();
  const Eigen::Index nv = mesh.numVertices ();
  Eigen::MatrixX3d vc (nv, 3);
  for (Eigen::Index i = 0; i < nv; ++i)
    vc.row (i) = (world_to_camera * mesh.vertices.row (i).transpose ()).transpose ();

  const double eps_z = 1e-9;
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    const Eigen::Vector3d a = vc.row (mesh.faces (f, 0)).transpose ();
    const Eigen::Vector3d b = vc.row (mesh.faces (f, 1)).transpose ();
    const Eigen::Vector3d c = vc.row (mesh.faces (f, 2)).transpose ();
    // Triangles crossing the camera plane cannot be projected; they are nearer than any depth
    // camera measures (min_depth > 0), so only the part beyond min_depth would matter: skip them
    // when wholly nearer than min_depth, and clip their pixel box to the image otherwise.
    if (a.z () < camera.min_depth && b.z () < camera.min_depth && c.z () < camera.min_depth)
      continue;
    if (a.z () > camera.max_depth && b.z () > camera.max_depth && c.z () > camera.max_depth)
      continue;
    double umin, umax, vmin, vmax;
    if (a.z () > eps_z && b.z () > eps_z && c.z () > eps_z) {
      const double ua = camera.fx * a.x () / a.z () + camera.cx, va = camera.fy * a.y () / a.z () + camera.cy;
      const double ub = camera.fx * b.x () / b.z () + camera.cx, vb = camera.fy * b.y () / b.z () + camera.cy;
      const double uc = camera.fx * c.x () / c.z () + camera.cx, vcc = camera.fy * c.y () / c.z () + camera.cy;
      umin = std::min ({ua, ub, uc});
      umax = std::max ({ua, ub, uc});
      vmin = std::min ({va, vb, vcc});
      vmax = std::max ({va, vb, vcc});
    }
    else {
      umin = vmin = 0.0;  // straddles the camera plane: test the whole image
      umax = camera.width;
      vmax = camera.height;
    }
    // Pixel centres (u + 0.5) inside [umin, umax].
    const int u0 = std::max (0, static_cast<int> (std::ceil (umin - 0.5)));
    const int u1 = std::min (camera.width - 1, static_cast<int> (std::floor (umax - 0.5)));
    const int v0 = std::max (0, static_cast<int> (std::ceil (vmin - 0.5)));
    const int v1 = std::min (camera.height - 1, static_cast<int> (std::floor (vmax - 0.5)));
    if (u0 > u1 || v0 > v1)
      continue;
    const Eigen::Vector3d e1 = b - a, e2 = c - a;
    const Eigen::Vector3d normal = e1.cross (e2);
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        // Ray from the camera centre with z component 1, so the ray parameter is the depth.
        const Eigen::Vector3d d ((u + 0.5 - camera.cx) / camera.fx, (v + 0.5 - camera.cy) / camera.fy, 1.0);
        // Moller-Trumbore with origin 0.
        const Eigen::Vector3d p = d.cross (e2);
        const double det = e1.dot (p);
        if (det == 0.0)
          continue;
        const double inv = 1.0 / det;
        const Eigen::Vector3d s = -a;
        const double bu = s.dot (p) * inv;
        if (bu < 0.0 || bu > 1.0)
          continue;
        const Eigen::Vector3d q = s.cross (e1);
        const double bv = d.dot (q) * inv;
        if (bv < 0.0 || bu + bv > 1.0)
          continue;
        const double t = e2.dot (q) * inv;
        if (t < camera.min_depth || t > camera.max_depth)
          continue;
        const std::size_t k = img.index (u, v);
        if (t < zbuf[k]) {  // strict: equal depth keeps the lower face index
          zbuf[k] = t;
          img.face[k] = static_cast<int> (f);
          img.barycentric[k] = Eigen::Vector3d (1.0 - bu - bv, bu, bv);
          back[k] = normal.dot (d) >= 0.0 ? 1 : 0;  // facing away from the camera
        }
      }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (img.face[k] >= 0 && !back[k])
      img.depth[k] = zbuf[k];
    else {
      img.face[k] = -1;
      img.barycentric[k].setZero ();
    }
  }
  return img;
}

std::vector<std::string>
cameraPresetNames ()
{
  return {"front", "three", "complete"};
}

std::vector<DepthCamera>
cameraPreset (const std::string& name, const TriangleMesh& mesh, double distance)
{
  if (!(distance > 0.0)) {
    std::ostringstream msg;
    msg << "cameraPreset: the camera distance must be positive (got " << distance << ")";
    throw InputError (msg.str ());
  }
  if (mesh.empty ())
    throw InputError ("cameraPreset: the mesh is empty");
  const Eigen::Vector3d target =
      0.5 * (mesh.vertices.colwise ().minCoeff () + mesh.vertices.colwise ().maxCoeff ()).transpose ();
  std::vector<DepthCamera> cams;
  int count = 0;
  if (name == "front")
    count = 1;
  else if (name == "three")
    count = 3;
  else if (name == "complete")
    return cams;
  else
    throw InputError ("cameraPreset: unknown camera preset '" + name + "'; use front, three or complete");
  const double pi = 3.14159265358979323846;
  // The distance is a minimum: a pose taller than the field of view at that distance (arms
  // raised) moves the cameras back in 5 cm steps until every vertex is inside the image with a
  // 2 % margin, so that no preset scan cuts off a hand or a foot.
  for (double d = distance;; d += 0.05) {
    cams.clear ();
    bool inside = true;
    for (int i = 0; i < count; ++i) {
      const double azimuth = 2.0 * pi * i / 3.0;  // 120 degrees apart, first in front (+Z)
      const Eigen::Vector3d dir (std::sin (azimuth), 0.0, std::cos (azimuth));
      cams.push_back (DepthCamera::lookingAt (target + d * dir, target));
      const DepthCamera& cam = cams.back ();
      const Eigen::Isometry3d w2c = cam.camera_to_world.inverse ();
      for (Eigen::Index k = 0; k < mesh.numVertices () && inside; ++k) {
        const Eigen::Vector3d p = w2c * mesh.vertices.row (k).transpose ();
        const double u = cam.fx * p.x () / p.z () + cam.cx, v = cam.fy * p.y () / p.z () + cam.cy;
        inside = p.z () > cam.min_depth && u > 0.02 * cam.width && u < 0.98 * cam.width &&
                 v > 0.02 * cam.height && v < 0.98 * cam.height;
      }
    }
    if (inside || d > distance + 20.0)
      break;
  }
  return cams;
}

} // namespace autopose
