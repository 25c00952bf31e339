# A tiny downstream project: builds against an installed autopose through find_package only.
cmake_minimum_required(VERSION 3.16)
project(autopose_downstream LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(autopose REQUIRED)

add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE autopose::common autopose::surface)
# Modules that may or may not be installed yet (the pipeline grows): link what exists.
foreach(_module features registration simulation)
  if(TARGET autopose::${_module})
    target_link_libraries(downstream PRIVATE autopose::${_module})
    string(TOUPPER ${_module} _upper)
    target_compile_definitions(downstream PRIVATE DOWNSTREAM_HAS_${_upper})
  endif()
endforeach()
