cmake_minimum_required(VERSION 3.16)
# C is enabled too: VTK's MPI probe (pulled in by PCL) otherwise prints "Could NOT find MPI".
project(autopose VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
option(BUILD_SHARED_LIBS "Build the autopose libraries as shared libraries" ON)
# Installed tools find the installed libraries.
include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

option(AUTOPOSE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AUTOPOSE_BUILD_TOOLS "Build the command-line tools" ON)
option(AUTOPOSE_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
set(AUTOPOSE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the real scans used by tests and benchmarks (never copied into the repository)")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(AutoposeCompilerSettings)
include(AutoposeDependencies)
include(AutoposeTargets)

add_subdirectory(common)
add_subdirectory(surface)
add_subdirectory(simulation)
add_subdirectory(features)
add_subdirectory(registration)
if(AUTOPOSE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(AUTOPOSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

include(AutoposeInstall)
include(AutoposeDocs)
