# API reference (optional): `cmake --build build --target autopose_doc` writes HTML to
# build/doc/html when Doxygen is installed (Debian package doxygen). Public headers only; the
# warnings list every public class, function or member left undocumented.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(DOXYGEN_PROJECT_NAME "autopose")
  set(DOXYGEN_PROJECT_BRIEF "Automatic posing of a human template mesh to a point cloud (PCL modules)")
  set(DOXYGEN_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/doc")
  set(DOXYGEN_EXTRACT_ALL NO)
  set(DOXYGEN_WARN_IF_UNDOCUMENTED YES)
  set(DOXYGEN_WARN_LOGFILE "${CMAKE_BINARY_DIR}/doc/doxygen_warnings.txt")
  set(DOXYGEN_EXCLUDE_PATTERNS "*/impl/*" "*/detail/*")
  set(DOXYGEN_EXCLUDE_SYMBOLS "detail" "*::detail::*")
  set(DOXYGEN_FILE_PATTERNS "*.h" "*.doxy")
  set(DOXYGEN_EXTENSION_MAPPING "doxy=C++")
  set(DOXYGEN_USE_MDFILE_AS_MAINPAGE "${CMAKE_SOURCE_DIR}/README.md")
  set(DOXYGEN_GENERATE_LATEX NO)
  set(DOXYGEN_QUIET YES)
  doxygen_add_docs(autopose_doc
    "${CMAKE_SOURCE_DIR}/README.md"
    "${CMAKE_SOURCE_DIR}/common/include" "${CMAKE_SOURCE_DIR}/surface/include"
    "${CMAKE_SOURCE_DIR}/simulation/include" "${CMAKE_SOURCE_DIR}/features/include"
    "${CMAKE_SOURCE_DIR}/features/features.doxy" "${CMAKE_SOURCE_DIR}/registration/include"
    COMMENT "API reference (Doxygen) in ${CMAKE_BINARY_DIR}/doc/html")
endif()
