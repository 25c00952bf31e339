# Every dependency comes from Debian 12 packages (scripts/install_deps.sh).
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features registration surface filters visualization)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(assimp REQUIRED)
find_package(Boost REQUIRED COMPONENTS filesystem)
find_package(FLANN QUIET)
if(NOT TARGET FLANN::FLANN)
  # PCL's own find module defines FLANN::FLANN when PCL is found.
  message(FATAL_ERROR "FLANN::FLANN not found (install libflann-dev)")
endif()

# Spectra is header-only (libspectra-dev); its CMake config may be absent on some systems.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsShiftSolver.h REQUIRED)
add_library(autopose_spectra INTERFACE)
target_include_directories(autopose_spectra SYSTEM INTERFACE "${SPECTRA_INCLUDE_DIR}")

# TetGen (libtet1.5-dev) ships no CMake config.
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY NAMES tet REQUIRED)

find_package(GTest)
