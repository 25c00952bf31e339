#pragma once
// The template side of autopose_pose, loaded once for one scan or a whole batch: the mesh, its up
// axis (-up) and the template bundle (cached: surface/template_bundle.h).

#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/registration/template_check.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include "pose_tool_arguments.h"

namespace autopose {
namespace tools {

/** The template mesh and its bundle, with the times spent. */
struct PosingTemplate
{
  TriangleMesh mesh;
  TemplateBundle bundle;
  double load_ms = 0.0, bundle_ms = 0.0;
};

/** Loads the template (-up resolved into a.options), then its bundle from the cache or built. */
inline PosingTemplate
loadPosingTemplate (ToolArguments& a)
{
  using namespace pcl::console;
  PosingTemplate t;
  TicToc tt;
  tt.tic ();
  t.mesh = a.template_path == "default" ? loadDefaultTemplate () : loadMesh (a.template_path);
  requireTemplateMesh (t.mesh, a.template_path);
  // The rest-pose labelling's up axis (issue 21: Z-up templates); auto runs the extremity check.
  a.options.extrema.template_up = registration::resolveTemplateUp (
      a.up, a.up == "auto" ? registration::checkTemplateShape (t.mesh) : registration::TemplateShapeCheck ());
  if (a.up == "auto")
    print_info ("  -up auto: %s\n", registration::axisName (a.options.extrema.template_up).c_str ());
  t.load_ms = tt.toc ();
  tt.tic ();
  print_highlight ("Template bundle ");
  TemplateBundleOptions bundle_options;
  std::string status;
  const std::string cache = a.no_cache ? std::string () : defaultTemplateBundleCachePath (t.mesh, bundle_options);
  t.bundle = loadOrBuildTemplateBundle (t.mesh, cache, bundle_options, nullptr, &status);
  print_info ("%s: %ld control vertices, %ld tets\n", status.c_str (), static_cast<long> (t.bundle.control_mesh.numVertices ()),
              static_cast<long> (t.bundle.volume.numTetrahedra ()));
  t.bundle_ms = tt.toc ();
  return t;
}

} // namespace tools
} // namespace autopose
