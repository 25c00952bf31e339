# Warnings, ccache and sanitizers for autopose's own targets (never -march=native: PCL #6184).
find_program(AUTOPOSE_CCACHE ccache)
if(AUTOPOSE_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER "${AUTOPOSE_CCACHE}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${AUTOPOSE_CCACHE}")
endif()

add_library(autopose_build_flags INTERFACE)
target_compile_options(autopose_build_flags INTERFACE -Wall -Wextra)
if(AUTOPOSE_SANITIZE)
  set(_san -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # Applied globally so that every object, test and tool shares one runtime.
  add_compile_options(${_san})
  add_link_options(-fsanitize=address,undefined)
  # Under ASan Eigen falls back to its hand-made aligned malloc (offset pointers), which Debian's
  # PCL (built without ASan) then frees with plain free(): a bad-free. glibc's malloc is already
  # 16-byte aligned on x86_64, so tell Eigen so, as it assumes in PCL's own build.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  set(AUTOPOSE_SANITIZER_SOURCES "${CMAKE_CURRENT_LIST_DIR}/sanitizer_default_options.cpp")
endif()
