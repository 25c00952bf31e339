# TetGen wrapper, kept in its own target because TetGen (libtet) is AGPL-3+: whoever links
# autopose_tetgen (and so autopose_surface, which builds the control volume with it) takes on
# the AGPL. Namespace autopose::tetgen, one function per header (libigl's igl::copyleft::tetgen).
autopose_add_library(tetgen
  SOURCES
    src/tetrahedralize.cpp
  PUBLIC_DEPS autopose_common
  PRIVATE_DEPS ${TETGEN_LIBRARY})
# TetrahedralMesh is a plain header of autopose_surface; the include path avoids a link cycle.
target_include_directories(autopose_tetgen
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../include>
  PRIVATE ${TETGEN_INCLUDE_DIR})
