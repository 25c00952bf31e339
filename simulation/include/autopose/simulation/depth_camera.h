#pragma once

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace autopose {

/** \brief A virtual pinhole depth camera (Kinect-like by default: 640 x 480, 57 x 43 degrees).
  *
  * Camera axes follow the depth-camera convention: x right, y down, z along the optical axis.
  * Pixel (u, v) (column, row; centre of the top-left pixel is (0.5, 0.5)) looks along
  * ((u - cx) / fx, (v - cy) / fy, 1) in camera coordinates.
  * \ingroup simulation
  */
struct DepthCamera
{
  int width = 640;    ///< image width in pixels
  int height = 480;   ///< image height in pixels
  double fx = 589.4;  ///< horizontal focal length in pixels: about 320 / tan(28.5 deg) = 589.37
  double fy = 609.0;  ///< vertical focal length in pixels: about 240 / tan(21.5 deg) = 609.28 (lookingAt: exact)
  double cx = 320.0;  ///< principal point, column in pixels (default: image centre)
  double cy = 240.0;  ///< principal point, row in pixels (default: image centre)
  double min_depth = 0.4;  ///< nearer surfaces are not measured (mesh units; 0.4 m is Kinect's near limit)
  double max_depth = 8.0;  ///< farther surfaces are not measured (mesh units)
  /** Camera pose: maps camera coordinates (x right, y down, z forward) to world coordinates; its
    * translation is the camera centre. Identity: at the origin looking along +Z. */
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity ();

  /** \brief A camera at eye looking at target, with up as close to "up" in the image as possible.
    * \param[in] eye camera centre (world)
    * \param[in] target point on the optical axis
    * \param[in] up world up direction (default +Y)
    * \param[in] width image width in pixels
    * \param[in] height image height in pixels
    * \param[in] hfov_deg horizontal field of view in degrees
    * \param[in] vfov_deg vertical field of view in degrees
    * \throws InputError for eye == target, up parallel to the view, non-positive sizes or FOVs
    *         outside (0, 180) */
  static DepthCamera
  lookingAt (const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
             const Eigen::Vector3d& up = Eigen::Vector3d::UnitY (), int width = 640, int height = 480,
             double hfov_deg = 57.0, double vfov_deg = 43.0);

  /** The camera centre in world coordinates. */
  Eigen::Vector3d
  centre () const { return camera_to_world.translation (); }

  /** Unit viewing ray of pixel position (u, v) in world coordinates. */
  Eigen::Vector3d
  rayDirection (double u, double v) const;
};

/** \brief A rendered depth image: for each pixel the first surface its ray meets. */
struct DepthImage
{
  int width = 0;   ///< image width in pixels (the camera's)
  int height = 0;  ///< image height in pixels (the camera's)
  std::vector<double> depth;               ///< distance along the optical axis (z), 0 = no hit
  std::vector<int> face;                   ///< hit triangle, -1 = no hit
  std::vector<Eigen::Vector3d> barycentric;///< barycentric coordinates of the hit in its face

  /** Index of pixel (column u, row v). */
  std::size_t
  index (int u, int v) const { return static_cast<std::size_t> (v) * static_cast<std::size_t> (width) + static_cast<std::size_t> (u); }
};

/** \brief Casts one ray per pixel centre against the mesh (exact ray-triangle intersection,
  * nearest hit wins, ties to the lower face index, so occlusion, including self-occlusion, is
  * exact). Back faces (facing away from the camera) are not measured: a ray whose nearest hit
  * is a back face gives no point.
  * \param[in] mesh the scene
  * \param[in] camera the camera
  * \return the depth image
  */
DepthImage
renderDepth (const TriangleMesh& mesh, const DepthCamera& camera);

/** \brief Names of the camera presets: "front" (one camera at 2.5 m in front of the person),
  * "three" (three cameras 120 degrees apart around the vertical axis, the paper's Figure 6),
  * "complete" (no camera: area-uniform samples of the whole surface). */
std::vector<std::string>
cameraPresetNames ();

/** \brief Cameras of a preset, aimed at the centre of the mesh's bounding box, at the given
  * horizontal distance, at the height of that centre; the first camera looks at the person's
  * front (the default template faces +Z).
  * \param[in] name "front", "three" or "complete" (empty list)
  * \param[in] mesh the scene (for its bounding box)
  * \param[in] distance minimum camera distance from the target (mesh units; 2.5 m by default);
  *            cameras move back in 5 cm steps until every vertex is inside every image (2 % margin)
  * \throws InputError naming the preset and listing the valid names when unknown */
std::vector<DepthCamera>
cameraPreset (const std::string& name, const TriangleMesh& mesh, double distance = 2.5);

} // namespace autopose
