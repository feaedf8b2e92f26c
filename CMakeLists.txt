cmake_minimum_required(VERSION 3.15...3.31)
project(mvltl VERSION 0.1.0 LANGUAGES CXX)

# One build for the C++ library, the `mvplan` CLI, the pybind11 module `mvltl._core`
# and the C++ tests (see docs/architecture.md). Modules are folders under cpp/src;
# each folder's sources are collected, so adding a file needs no edit here.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)   # the static library is linked into the Python module
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(MVLTL_BUILD_TESTS "Build the C++ tests (Catch2)" ON)
option(MVLTL_BUILD_PYTHON "Build the Python module mvltl._core" ON)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)                 # imported target: fcl
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)                 # imported target: PNG::PNG (occupancy grid maps)
find_package(nanoflann REQUIRED)          # imported target: nanoflann::nanoflann (k-d tree of the planner)

file(GLOB_RECURSE MVLTL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(mvltl_core STATIC ${MVLTL_SOURCES})
target_include_directories(mvltl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
target_link_libraries(mvltl_core PUBLIC Eigen3::Eigen fcl yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(mvltl_core PRIVATE PNG::PNG)
target_link_libraries(mvltl_core PRIVATE nanoflann::nanoflann)
target_compile_options(mvltl_core PRIVATE -Wall -Wextra)

add_executable(mvplan cpp/apps/mvplan.cpp)
target_link_libraries(mvplan PRIVATE mvltl_core)

if(MVLTL_BUILD_PYTHON AND SKBUILD)
  find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB MVLTL_BINDINGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp)
  pybind11_add_module(_core MODULE ${MVLTL_BINDINGS})
  target_link_libraries(_core PRIVATE mvltl_core)
  install(TARGETS _core DESTINATION mvltl)
  # mvplan ships inside the wheel; the console-script shim in python/mvltl/_mvplan.py runs it.
  install(TARGETS mvplan DESTINATION mvltl/bin)
  # The example specs and maps ship too (mvltl.data finds them; `mvltl demo` plans one).
  install(DIRECTORY examples/ DESTINATION mvltl/examples)
endif()

if(MVLTL_BUILD_TESTS AND NOT SKBUILD)
  find_package(Catch2 REQUIRED)
  enable_testing()
  file(GLOB_RECURSE MVLTL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/*.cpp)
  add_executable(mvltl_tests ${MVLTL_TEST_SOURCES})
  target_link_libraries(mvltl_tests PRIVATE mvltl_core Catch2::Catch2)
  include(Catch)
  catch_discover_tests(mvltl_tests)
endif()

# The OMPL comparison benchmark (benchmarks/planner.py's RRT* column), built when OMPL is
# installed (`make test`'s set-up installs it; `make demo`'s does not need it).
if(NOT SKBUILD)
  find_package(ompl QUIET)                 # OMPL_INCLUDE_DIRS / OMPL_LIBRARIES
  if(ompl_FOUND OR OMPL_FOUND)
    add_executable(bench_ompl_rrtstar cpp/apps/bench_ompl_rrtstar.cpp)
    target_include_directories(bench_ompl_rrtstar SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
    target_link_libraries(bench_ompl_rrtstar PRIVATE mvltl_core ${OMPL_LIBRARIES})
  else()
    message(STATUS "OMPL not found: bench_ompl_rrtstar (the OMPL comparison benchmark) is not built")
  endif()
endif()
