cmake_minimum_required(VERSION 3.25)
# C is declared because PCL's VTK dependency looks for MPI::MPI_C (see LIBRARIES.md).
project(scantour VERSION 0.1.0 DESCRIPTION "Tour planning for mobile laser scanning" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SCANTOUR_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(SCANTOUR_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(SCANTOUR_WERROR "Treat warnings in scantour's own code as errors" OFF)
option(SCANTOUR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SCANTOUR_FUZZ "Build the libFuzzer harnesses (clang only; tests/fuzz, docs/fuzzing.md)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/ScantourWarnings.cmake)

set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

if(SCANTOUR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SCANTOUR_FUZZ)
  # The library code gets coverage instrumentation and the sanitizers; the fuzz targets link
  # libFuzzer itself (tests/fuzz/CMakeLists.txt).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SCANTOUR_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- third-party packages (all from Debian 12) -------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
find_package(octomap REQUIRED)
find_package(embree 3 REQUIRED)
find_package(ompl REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(PROJ REQUIRED IMPORTED_TARGET proj)
# GDAL/OGR reads POI layers (GeoPackage, GeoJSON, Shapefile) and writes plan.gpkg: in
# src/io/poi_layer_ogr.cpp and src/io/gpkg_writer.cpp only (and src/io/gdal_session.hpp).
find_package(GDAL 3 REQUIRED)
# COIN-OR CLP for the covering tour's LP bound (src/tour/lp_bound.cpp; linked privately into
# scantour_tour, no public header includes it).
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
# Open MPI for `scantour campaign` under mpirun (docs/cli.md); without it a campaign runs in one
# process. SCANTOUR_MPI=OFF builds without it even where it is installed.
option(SCANTOUR_MPI "Build the campaign's Open MPI engine when MPI is found" ON)
if(SCANTOUR_MPI)
  find_package(MPI COMPONENTS CXX)
endif()

# Python bindings (python/, docs/python.md): pybind11 and NumPy from Debian, for the system's
# interpreter (/usr/bin/python3, not a python3 found first on PATH such as a pyenv shim; give
# -DPython3_EXECUTABLE=... for another). SCANTOUR_BUILD_PYTHON: AUTO (default) builds them when
# pybind11, Python's headers and NumPy are found and the build is not a sanitizer or fuzzing
# build (Python cannot load a module built with AddressSanitizer); ON requires them; OFF skips.
set(SCANTOUR_BUILD_PYTHON AUTO CACHE STRING "Build the Python module: AUTO, ON or OFF")
set_property(CACHE SCANTOUR_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)
set(SCANTOUR_PYTHON OFF)
if(SCANTOUR_BUILD_PYTHON)  # AUTO and ON are true, OFF is false
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
  if(Python3_FOUND)
    find_package(pybind11 2.10 CONFIG QUIET)
  endif()
  if(SCANTOUR_BUILD_PYTHON STREQUAL "AUTO")
    if(SCANTOUR_SANITIZE OR SCANTOUR_FUZZ)
      message(STATUS "scantour: Python module not built in a sanitizer or fuzzing build")
    elseif(Python3_FOUND AND pybind11_FOUND)
      set(SCANTOUR_PYTHON ON)
    else()
      message(STATUS "scantour: Python module not built: it needs pybind11-dev, python3-dev and "
                     "python3-numpy for ${Python3_EXECUTABLE}")
    endif()
  elseif(NOT (Python3_FOUND AND pybind11_FOUND))
    message(FATAL_ERROR "SCANTOUR_BUILD_PYTHON=ON needs pybind11 (pybind11-dev) and Python 3 "
                        "with its headers and NumPy (python3-dev, python3-numpy)")
  else()
    set(SCANTOUR_PYTHON ON)
  endif()
  set(SCANTOUR_PYTHON_INSTALL_DIR "lib/python3.${Python3_VERSION_MINOR}/dist-packages" CACHE
      PATH "Where the install puts the Python module, under the prefix")
endif()

configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/scantour/core/version.hpp @ONLY)

add_subdirectory(src)
add_subdirectory(tools)

if(SCANTOUR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SCANTOUR_PYTHON)
  add_subdirectory(python)
endif()
if(SCANTOUR_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(SCANTOUR_FUZZ OR SCANTOUR_BUILD_TESTS)
  add_subdirectory(tests/fuzz)  # libFuzzer harnesses, or their corpus replays (docs/fuzzing.md)
endif()

# ---- install and package export ---------------------------------------------
install(DIRECTORY include/scantour DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_BINARY_DIR}/generated/scantour/core/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/scantour/core)
install(EXPORT scantourTargets NAMESPACE scantour::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/scantour)
configure_package_config_file(cmake/scantourConfig.cmake.in
  ${CMAKE_BINARY_DIR}/scantourConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/scantour)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/scantourConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
# The bundled scenes (clouds and scenarios), for trying the command after an install.
install(FILES datasets/README.md datasets/cross-room.ply datasets/cross-room.scenario.yaml
              datasets/nine-rooms.ply datasets/nine-rooms.scenario.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/scantour/datasets)
install(FILES ${CMAKE_BINARY_DIR}/scantourConfig.cmake ${CMAKE_BINARY_DIR}/scantourConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/scantour)
