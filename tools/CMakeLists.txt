# Thin command-line shells over the libraries (binaries autopose_*).
autopose_add_tool(template SOURCES autopose_template.cpp DEPS autopose_common pcl_common)
# -- correspondences --
autopose_add_tool(correspond SOURCES autopose_correspond.cpp
  DEPS autopose_registration autopose_features autopose_surface autopose_common pcl_visualization)
