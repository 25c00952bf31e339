#pragma once

#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/extrema_types.h>

#include <Eigen/Core>

#include <string>

namespace autopose {
namespace registration {

/** \brief What the posing's extremity detection sees on a template: how many extremities, and
  * the up axis they give. \ingroup registration */
struct TemplateShapeCheck
{
  /** Geodesic extremity candidates on the template's samples, or, when there are more than five,
    * those of labelling strength (ExtremaParameters::min_labelled_strength): 5 for a person. */
  int extremities = 0;
  bool looks_human = false;  ///< exactly five extremities
  /** With five: the unit vector from the feet's midpoint to the head. The head is the extremity
    * of smallest summed geodesic distance to the four others, the feet the two geodesically
    * farthest from it (geodesics do not change with the pose, so this holds in an A- or T-pose). */
  Eigen::Vector3d up = Eigen::Vector3d::Zero ();
  int up_axis = -1;          ///< 0, 1, 2 (x, y, z): the coordinate axis nearest up; -1 without five
  int up_sign = 0;           ///< +1 or -1: the sign of up along that axis
  double up_alignment = 0.0; ///< |cos| of the angle between up and that axis
  std::string message;       ///< "this mesh does not look like a person: N extremities found (...)" or empty
};

/** \brief Runs the posing's extremity detection (analyseBody on sampleMeshUniform samples with
  * autopose_pose's sample count and seed) on a template and reads the extremities and up axis.
  * \param[in] mesh a closed template
  * \param[in] parameters the extremity parameters (the posing's defaults)
  * \param[in] samples surface samples (autopose_pose's default: 20000) */
TemplateShapeCheck
checkTemplateShape (const TriangleMesh& mesh, const ExtremaParameters& parameters = ExtremaParameters (),
                    int samples = 20000);

/** \brief The up vector of "-up x|y|z|-x|-y|-z|auto": the axis given, or the detected one
  * (check.up_axis/up_sign) for auto.
  * \throws InputError naming the option for an unknown value, or for auto when the check found
  *         no five extremities or up lies far from every axis (alignment < 0.8) */
Eigen::Vector3d
resolveTemplateUp (const std::string& value, const TemplateShapeCheck& check, const std::string& option = "-up");

/** \brief Name of an axis vector ("+y", "-z"), or "(x, y, z)" when it is not an axis. */
std::string
axisName (const Eigen::Vector3d& axis);

} // namespace registration
} // namespace autopose
