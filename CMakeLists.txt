cmake_minimum_required(VERSION 3.24...3.31)
# The version lives in one place, pyproject.toml's [project].version; cpp/common/version.cpp is
# generated from it (common/version.hpp), so a version change recompiles one file.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml _as_version_line REGEX "^version = ")
string(REGEX REPLACE "^version = \"([0-9]+\\.[0-9]+\\.[0-9]+)\".*" "\\1" _as_version "${_as_version_line}")
project(activeseat VERSION ${_as_version} LANGUAGES C CXX)

# Ceres 2.2 (Debian 13) requires C++17.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static core links into the Python module
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

if(DEFINED SKBUILD)
  set(_as_python_default ON)
else()
  set(_as_python_default OFF)
endif()
option(ACTIVESEAT_BUILD_PYTHON "Build the activeseat._core pybind11 module" ${_as_python_default})
option(ACTIVESEAT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ACTIVESEAT_BUILD_BENCH "Build the Google Benchmark executable (if found)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# ccache when present (a launcher given on the command line or in the environment wins). Set
# ACTIVESEAT_CCACHE=OFF to build without it.
option(ACTIVESEAT_CCACHE "Compile through ccache when it is installed" ON)
if(ACTIVESEAT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER AND NOT DEFINED ENV{CMAKE_CXX_COMPILER_LAUNCHER})
  find_program(ACTIVESEAT_CCACHE_PROGRAM ccache)
  if(ACTIVESEAT_CCACHE_PROGRAM)
    set(CMAKE_C_COMPILER_LAUNCHER ${ACTIVESEAT_CCACHE_PROGRAM})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${ACTIVESEAT_CCACHE_PROGRAM})
    message(STATUS "ccache: ${ACTIVESEAT_CCACHE_PROGRAM}")
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# No version in find_package: SUNDIALS' config-version file only accepts the same major version,
# and Debian 12 ships 6.4 while Debian 13 ships 7.1. Check the floor by hand instead.
find_package(SUNDIALS REQUIRED COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense)
if(SUNDIALS_VERSION VERSION_LESS 6.4)
  message(FATAL_ERROR "SUNDIALS >= 6.4 required, found ${SUNDIALS_VERSION}")
endif()
message(STATUS "SUNDIALS ${SUNDIALS_VERSION}")
find_package(Ceres REQUIRED)
if(Ceres_VERSION VERSION_LESS 2.1)
  message(FATAL_ERROR "Ceres >= 2.1 required, found ${Ceres_VERSION}")
endif()
find_package(DSDP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)
# Device layer: HDF5 (C API, serial build) for the telemetry writer, nlohmann/json for the
# control socket's JSON lines, comedilib (optional) for DAQ cards.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5_SERIAL QUIET IMPORTED_TARGET hdf5-serial)
if(HDF5_SERIAL_FOUND)
  add_library(activeseat_hdf5 ALIAS PkgConfig::HDF5_SERIAL)
  message(STATUS "HDF5 ${HDF5_SERIAL_VERSION} (pkg-config hdf5-serial)")
else()
  # Debian's plain `hdf5` pkg-config module may be the MPI build; ask CMake's module for serial.
  set(HDF5_PREFER_PARALLEL OFF)
  find_package(HDF5 REQUIRED COMPONENTS C)
  add_library(activeseat_hdf5 INTERFACE)
  target_link_libraries(activeseat_hdf5 INTERFACE HDF5::HDF5)
endif()
find_package(nlohmann_json 3.9 REQUIRED)
option(ACTIVESEAT_WITH_COMEDI "Build the comedi DAQ backend when comedilib is found" ON)
if(ACTIVESEAT_WITH_COMEDI)
  pkg_check_modules(COMEDI QUIET IMPORTED_TARGET comedilib)
endif()
if(COMEDI_FOUND)
  message(STATUS "comedilib ${COMEDI_VERSION}: the comedi backend is built")
else()
  message(STATUS "comedilib not found: the comedi backend is not built")
endif()

# ---- core library: one static library per layer, one folder per layer under cpp/ ---------------
# Layers point only down (README "Layers"): each layer compiles against an include view that
# holds its own folder and the folders of the layers below it (symbolic links under
# <build>/layers/<layer>/), so an upward #include fails to compile. The ctest `layering` checks
# the views against this table.
configure_file(cmake/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp @ONLY)
set(ACTIVESEAT_LAYERS "")
function(activeseat_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 L "" "" "DEPENDS;PRIVATE_LIBS;EXTRA_SOURCES")
  set(view ${CMAKE_CURRENT_BINARY_DIR}/layers/${name})
  set(visible ${name})
  foreach(dep IN LISTS L_DEPENDS)
    list(APPEND visible ${dep} ${ACTIVESEAT_LAYER_${dep}_VISIBLE})
  endforeach()
  list(REMOVE_DUPLICATES visible)
  set(ACTIVESEAT_LAYER_${name}_VISIBLE ${visible} PARENT_SCOPE)
  file(REMOVE_RECURSE ${view})
  file(MAKE_DIRECTORY ${view})
  foreach(folder IN LISTS visible)
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/cpp/${folder} ${view}/${folder} SYMBOLIC)
  endforeach()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/${name}/*.cpp)
  if(name STREQUAL "device" AND NOT COMEDI_FOUND)
    # cpp/device/comedi_*.cpp need comedilib; without it they are left out (ACTIVESEAT_HAVE_COMEDI).
    list(FILTER sources EXCLUDE REGEX "/cpp/device/comedi_[^/]*\\.cpp$")
  endif()
  add_library(activeseat_${name} STATIC ${sources} ${L_EXTRA_SOURCES})
  target_include_directories(activeseat_${name} PUBLIC ${view})
  target_compile_options(activeseat_${name} PRIVATE -Wall -Wextra -Wno-unused-parameter)
  list(TRANSFORM L_DEPENDS PREPEND activeseat_ OUTPUT_VARIABLE dep_targets)
  target_link_libraries(activeseat_${name} PUBLIC ${dep_targets} PRIVATE ${L_PRIVATE_LIBS})
  set(ACTIVESEAT_LAYERS ${ACTIVESEAT_LAYERS} ${name} PARENT_SCOPE)
endfunction()

activeseat_layer(common EXTRA_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
target_link_libraries(activeseat_common PUBLIC Eigen3::Eigen)
activeseat_layer(plant DEPENDS common PRIVATE_LIBS tomlplusplus::tomlplusplus)
activeseat_layer(metrics DEPENDS plant)
# SUNDIALS stays private: on Debian 13 its headers pull <mpi.h>; no public header includes them.
activeseat_layer(sim DEPENDS metrics PRIVATE_LIBS SUNDIALS::cvode SUNDIALS::nvecserial
                 SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
activeseat_layer(runtime DEPENDS sim)
activeseat_layer(synthesis DEPENDS runtime PRIVATE_LIBS DSDP::dsdp Threads::Threads)
activeseat_layer(controller_files DEPENDS synthesis PRIVATE_LIBS tomlplusplus::tomlplusplus)
activeseat_layer(ident DEPENDS plant PRIVATE_LIBS Ceres::ceres)
activeseat_layer(device DEPENDS controller_files
                 PRIVATE_LIBS tomlplusplus::tomlplusplus activeseat_hdf5 nlohmann_json::nlohmann_json
                              Threads::Threads)
if(COMEDI_FOUND)
  target_link_libraries(activeseat_device PRIVATE PkgConfig::COMEDI)
  target_compile_definitions(activeseat_device PUBLIC ACTIVESEAT_HAVE_COMEDI=1)
endif()
# Everything above the layers (bindings, daemon, tests, benchmarks) links the whole core.
add_library(activeseat_core INTERFACE)
target_link_libraries(activeseat_core INTERFACE activeseat_device activeseat_ident)

# ---- device executables -------------------------------------------------------------------------
# activeseat-virtual-rig: the UDP I/O box simulator (cpp/device/virtual_rig.hpp, docs/rig.md).
add_executable(activeseat-virtual-rig tools/activeseat_virtual_rig.cpp)
target_link_libraries(activeseat-virtual-rig PRIVATE activeseat_core)
target_compile_options(activeseat-virtual-rig PRIVATE -Wall -Wextra -Wno-unused-parameter)
# activeseatd: the rig daemon (cpp/device/daemon.hpp, docs/rig.md).
add_executable(activeseatd tools/activeseatd.cpp)
target_link_libraries(activeseatd PRIVATE activeseat_core nlohmann_json::nlohmann_json)
# --help names the templates: next to an installed daemon, else this source tree's data/rig.
target_compile_definitions(activeseatd PRIVATE
  ACTIVESEAT_RIG_TEMPLATE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data/rig")
target_compile_options(activeseatd PRIVATE -Wall -Wextra -Wno-unused-parameter)

# ---- C++ tests ---------------------------------------------------------------------------------
if(ACTIVESEAT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB ACTIVESEAT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/*.cpp)
  add_executable(activeseat_tests ${ACTIVESEAT_TEST_SOURCES})
  target_link_libraries(activeseat_tests PRIVATE activeseat_core GTest::gtest_main
    nlohmann_json::nlohmann_json activeseat_hdf5)
  target_compile_definitions(activeseat_tests PRIVATE
    ACTIVESEAT_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    ACTIVESEAT_VIRTUAL_RIG="$<TARGET_FILE:activeseat-virtual-rig>"
    ACTIVESEATD="$<TARGET_FILE:activeseatd>")
  add_dependencies(activeseat_tests activeseat-virtual-rig activeseatd)
  gtest_discover_tests(activeseat_tests DISCOVERY_TIMEOUT 60)
  # The layer table for the `layering` test (cmake/check_layers.cmake).
  set(_as_table "set(LAYERS ${ACTIVESEAT_LAYERS})\nset(VIEWS_DIR ${CMAKE_CURRENT_BINARY_DIR}/layers)\n")
  foreach(_as_layer IN LISTS ACTIVESEAT_LAYERS)
    string(APPEND _as_table "set(VISIBLE_${_as_layer} ${ACTIVESEAT_LAYER_${_as_layer}_VISIBLE})\n")
  endforeach()
  get_target_property(_as_eigen_dirs Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  list(TRANSFORM _as_eigen_dirs PREPEND -I)
  string(APPEND _as_table "set(EXTRA_INCLUDES ${_as_eigen_dirs})\n")
  string(APPEND _as_table "set(SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})\nset(CXX ${CMAKE_CXX_COMPILER})\n")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/layers/table.cmake "${_as_table}")
  add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DTABLE=${CMAKE_CURRENT_BINARY_DIR}/layers/table.cmake
           -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_layers.cmake)
endif()

# ---- benchmarks ----------------------------------------------------------------------------------
if(ACTIVESEAT_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB ACTIVESEAT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
    add_executable(activeseat_bench ${ACTIVESEAT_BENCH_SOURCES})
    target_link_libraries(activeseat_bench PRIVATE activeseat_core benchmark::benchmark)
    target_compile_definitions(activeseat_bench PRIVATE
      ACTIVESEAT_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
      ACTIVESEAT_VIRTUAL_RIG="$<TARGET_FILE:activeseat-virtual-rig>")
    add_dependencies(activeseat_bench activeseat-virtual-rig)
  else()
    message(STATUS "Google Benchmark not found: activeseat_bench is not built")
  endif()
endif()

# ---- Python module ---------------------------------------------------------------------------------
if(ACTIVESEAT_BUILD_PYTHON)
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  # pybind11_add_module links with -flto (-fno-fat-lto-objects) unless
  # CMAKE_INTERPROCEDURAL_OPTIMIZATION is defined: every rebuild then re-generates the code of
  # all binding objects at link time (~50 s on a 2-core machine, after any change in the core,
  # which the module links). The bindings are thin wrappers around the (non-LTO) core, so this
  # is off unless asked for.
  option(ACTIVESEAT_PYTHON_LTO "Link the Python module with pybind11's LTO flags" OFF)
  if(NOT ACTIVESEAT_PYTHON_LTO AND NOT DEFINED CMAKE_INTERPROCEDURAL_OPTIMIZATION)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
  endif()
  file(GLOB ACTIVESEAT_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/bindings/*.cpp)
  pybind11_add_module(_core MODULE ${ACTIVESEAT_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE activeseat_core)
  # The bindings are thin glue (conversions and dispatch; the numerics live in the -O3 core), and
  # pybind11's templates make them the slowest units to compile: -O1 compiles them in about 2/3
  # of the time of -O3 (BENCHMARKS.md, "Build"). Empty = the build type's flags.
  set(ACTIVESEAT_BINDINGS_OPT "-O1" CACHE STRING "Optimisation flag of the binding units")
  if(ACTIVESEAT_BINDINGS_OPT)
    target_compile_options(_core PRIVATE ${ACTIVESEAT_BINDINGS_OPT})
  endif()
  install(TARGETS _core LIBRARY DESTINATION activeseat COMPONENT python)
  # The virtual rig travels next to the module (activeseat/bin/activeseat-virtual-rig).
  install(TARGETS activeseat-virtual-rig RUNTIME DESTINATION activeseat/bin COMPONENT python)
  install(TARGETS activeseatd RUNTIME DESTINATION activeseat/bin COMPONENT python)
endif()

# Shipped parameter sets travel inside the wheel (activeseat.params.data_dir finds them there),
# and so do the synthetic rig logs (activeseat.io.rig_logs_dir; notebook 04, `activeseat fit`) and
# the shipped controller files (data/controllers/default.toml, made by tools/make_default_controller.py).
if(ACTIVESEAT_BUILD_PYTHON)
  install(DIRECTORY data/params DESTINATION activeseat/data COMPONENT python)
  install(DIRECTORY data/rig_logs DESTINATION activeseat/data COMPONENT python)
  install(DIRECTORY data/controllers DESTINATION activeseat/data COMPONENT python)
  # The daemon's configuration templates (activeseat.rig.rig_config_templates, activeseatd --help).
  install(DIRECTORY data/rig DESTINATION activeseat/data COMPONENT python)
endif()
