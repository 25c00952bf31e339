# Extrema correspondences (paper §2.2-2.3) and gradient-flow posing (paper §3.2-3.4).
# Two engineers append here: keep to your own list.
set(AUTOPOSE_REGISTRATION_SOURCES)

# -- correspondences (ExtremaCorrespondenceEstimation, rejector) --
list(APPEND AUTOPOSE_REGISTRATION_SOURCES
  src/extrema_body_graph.cpp
  src/extrema_mesh_graph.cpp
  src/extrema_detection.cpp
  src/extrema_scan_labelling.cpp
  src/extrema_subset_fit.cpp
  src/extrema_labelling_messages.cpp
  src/extrema_extension.cpp
  src/extrema_matcher.cpp
  src/extrema_correspondence_estimation.cpp
  src/extrema_noise.cpp
  src/extrema_embedding_fit.cpp
  src/extremity_shape.cpp
  src/template_check.cpp)

# -- posing (NonRigidGradientFlowRegistration, invertible FEM) --
list(APPEND AUTOPOSE_REGISTRATION_SOURCES
  src/invertible_fem.cpp
  src/gradient_flow_solver.cpp
  src/solver_setup.cpp
  src/solver_springs.cpp
  src/solver_minimise.cpp
  src/solver_stage_correspondence.cpp
  src/recheck_rejection.cpp
  src/solver_stage_cloud.cpp
  src/solver_step_roll.cpp
  src/solver_step_limb.cpp
  src/pose_energy.cpp
  src/newton_solver.cpp
  src/mesh_distance.cpp
  src/extremity_scale.cpp
  src/surface_detail.cpp
  src/extremity_roll.cpp
  src/missing_limb.cpp
  src/limb_joints.cpp
  src/scan_denoise.cpp
  src/non_rigid_gradient_flow_registration.cpp)

# -- the posing pipeline (hypotheses, their posing and choice, acceptance) --
list(APPEND AUTOPOSE_REGISTRATION_SOURCES
  src/pose_hypothesis.cpp
  src/hypothesis_posing.cpp
  src/posing_pipeline.cpp
  src/pose_report.cpp)

# -- verification (pose_verification.h) --
list(APPEND AUTOPOSE_REGISTRATION_SOURCES
  src/pose_verification.cpp
  src/limb_hinges.cpp)

if(AUTOPOSE_REGISTRATION_SOURCES)
  autopose_add_library(registration
    SOURCES ${AUTOPOSE_REGISTRATION_SOURCES}
    PUBLIC_DEPS autopose_features autopose_surface autopose_common pcl_registration pcl_kdtree pcl_search FLANN::FLANN OpenMP::OpenMP_CXX)
endif()
