cmake_minimum_required(VERSION 3.20)
project(ohmdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(OHMDEM_NATIVE "Compile for this machine's CPU (-march=native)" OFF)
option(OHMDEM_TESTS "Build the Catch2 tests" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4)
# hypre (libhypre-dev) ships neither a CMake package nor a .pc file.
find_path(HYPRE_INCLUDE_DIR HYPRE.h PATH_SUFFIXES hypre REQUIRED)
find_library(HYPRE_LIBRARY HYPRE REQUIRED)
# voro++ (voro++-dev): Laguerre cells for surfaces = "voronoi"; no CMake package either.
find_path(VORO_INCLUDE_DIR voro++/voro++.hh REQUIRED)
find_library(VORO_LIBRARY voro++ REQUIRED)

# One core library: everything but main(). The executable, the tests and the
# benchmarks link it.
file(GLOB_RECURSE OHMDEM_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER OHMDEM_CORE_SOURCES EXCLUDE REGEX "/src/app/")
add_library(ohmdem_core STATIC ${OHMDEM_CORE_SOURCES})
target_include_directories(ohmdem_core PUBLIC ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
target_include_directories(ohmdem_core PRIVATE ${HYPRE_INCLUDE_DIR} ${VORO_INCLUDE_DIR})
target_link_libraries(ohmdem_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX MPI::MPI_CXX
  PkgConfig::LUA ${HDF5_C_LIBRARIES} ${HYPRE_LIBRARY} ${VORO_LIBRARY})
target_compile_definitions(ohmdem_core PUBLIC
  OHMDEM_VERSION="${PROJECT_VERSION}"
  OHMDEM_CASES_DIR="${CMAKE_SOURCE_DIR}/lua/cases"
  ${HDF5_DEFINITIONS})
target_compile_options(ohmdem_core PUBLIC -Wall -Wextra -Wpedantic)
if(OHMDEM_NATIVE)
  target_compile_options(ohmdem_core PUBLIC -march=native)
endif()
# Sanitizers for the whole build, e.g. -DOHMDEM_SANITIZE=address,undefined
# (the test "sanitizers" builds such a copy and runs a subset of the tests).
set(OHMDEM_SANITIZE "" CACHE STRING "comma-separated -fsanitize= list (empty: none)")
if(OHMDEM_SANITIZE)
  target_compile_options(ohmdem_core PUBLIC -fsanitize=${OHMDEM_SANITIZE} -fno-omit-frame-pointer
                                            -fno-sanitize-recover=all)
  target_link_options(ohmdem_core PUBLIC -fsanitize=${OHMDEM_SANITIZE})
  # The CI's sanitized copy builds at -O0 (a third less compile time) but
  # optimises the loops that packing, Laguerre cells and CG spend their time
  # in, so the scripts it runs stay quick (tests/sanitizers.cmake).
  set(OHMDEM_HOT_SOURCE_FLAGS "" CACHE STRING "extra flags for the hot-loop sources (sanitized CI copy)")
  if(OHMDEM_HOT_SOURCE_FLAGS)
    file(GLOB hot_sources ${CMAKE_SOURCE_DIR}/src/dem/*.cpp ${CMAKE_SOURCE_DIR}/src/geometry/*.cpp
         ${CMAKE_SOURCE_DIR}/src/packing/compaction.cpp ${CMAKE_SOURCE_DIR}/src/electric/conjugate_gradient.cpp
         ${CMAKE_SOURCE_DIR}/src/electric/network_laplacian.cpp ${CMAKE_SOURCE_DIR}/src/electric/preconditioner.cpp
         ${CMAKE_SOURCE_DIR}/src/electric/voronoi_surfaces.cpp ${CMAKE_SOURCE_DIR}/src/thermal/*.cpp)
    set_source_files_properties(${hot_sources} PROPERTIES COMPILE_OPTIONS "${OHMDEM_HOT_SOURCE_FLAGS}")
  endif()
endif()

add_executable(ohmdem src/app/main.cpp)
target_link_libraries(ohmdem PRIVATE ohmdem_core)
set_target_properties(ohmdem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(OHMDEM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(benchmarks)
