cmake_minimum_required(VERSION 3.18)
project(geodesc VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compiler

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Off by default: the binary must run on every x86-64-v2 CPU (Zen 2 without
# AVX-512 as well as Zen 5); the AVX-512 kernels are chosen at run time
# (util/cpu_features.h). On: for this machine only, not to be copied elsewhere.
option(GEODESC_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
option(GEODESC_TESTS "Build the unit tests" ON)
option(GEODESC_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
# On: each target's sources compile in batches (CMake's unity build), so that
# LibTorch's headers (20-50 s per file with GCC) are parsed once per batch, not
# once per file: the fresh-clone build is the largest part of CI. Off suits
# editing one file and rebuilding.
option(GEODESC_UNITY_BUILD "Compile sources in batches (unity build)" ON)
# The Python module (python/, needs pybind11-dev; -DGEODESC_PYTHON=OFF builds without it).
option(GEODESC_PYTHON "Build the Python module (import geodesc)" ON)
set(GEODESC_UNITY_BATCH 8 CACHE STRING "files per unity batch")
# Called for each target that compiles LibTorch- or OpenCV-heavy sources.
function(geodesc_unity target)
  if(GEODESC_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${GEODESC_UNITY_BATCH})
  endif()
endfunction()

if(GEODESC_NATIVE)
  add_compile_options(-march=native)
else()
  add_compile_options(-march=x86-64-v2 -mtune=generic)
endif()
if(GEODESC_SANITIZE)
  # -fno-sanitize-recover: a UBSan report fails the test instead of scrolling by.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Torch REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
find_library(TCMALLOC_LIB NAMES tcmalloc_minimal tcmalloc REQUIRED)
if(GEODESC_SANITIZE)
  # AddressSanitizer brings its own allocator; tcmalloc on top of it aborts.
  set(TCMALLOC_LIB "")
endif()

# --- geodesc_core: everything that does not need LibTorch (fast to compile) ---
file(GLOB GEODESC_CORE_SOURCES CONFIGURE_DEPENDS
  src/util/*.cc src/image/*.cc src/features/*.cc src/matching/*.cc src/retrieval/*.cc
  src/colmap/*.cc src/sfm/*.cc src/dataset/*.cc src/evaluation/*.cc src/frames/frame_method.cc)
# The SIFT-family descriptors need OpenCV only: in the core, so that the default
# sanitizer run (scripts/sanitize.sh, core stages) exercises DSP-SIFT, whose
# OpenCV calls once corrupted the heap (docs/BEYOND_THE_PAPER.md, part 4).
set(GEODESC_OPENCV_DESCRIBE_SOURCES src/describe/sift_descriptor.cc src/describe/dsp_sift.cc)
list(TRANSFORM GEODESC_OPENCV_DESCRIBE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
list(APPEND GEODESC_CORE_SOURCES ${GEODESC_OPENCV_DESCRIBE_SOURCES})
add_library(geodesc_core STATIC ${GEODESC_CORE_SOURCES})
# PIC: the static libraries are also linked into the Python extension module.
set_target_properties(geodesc_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(GEODESC_SANITIZE)
  # CGAL 5.5's segment traverser (Triangulation_segment_traverser_3_impl.h)
  # negates orientations it has not computed ("they were not calculated yet, or
  # they will no longer be used"), an invalid enum load that UBSan reports on
  # every visibility test. The enum check is off in the one file that
  # instantiates it; every other check stays on there.
  set_source_files_properties(src/sfm/visibility_filter.cc PROPERTIES COMPILE_OPTIONS "-fno-sanitize=enum"
                              SKIP_UNITY_BUILD_INCLUSION ON)
endif()
# The matcher's block product for each instruction set, chosen at run time
# (src/matching/block_product.h); Eigen's namespace is renamed inside them.
# Each is its own translation unit (never batched: its flags are its own).
set_source_files_properties(src/matching/block_product_avx512.cc PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512dq;-mavx512vl;-mavx2;-mfma" SKIP_UNITY_BUILD_INCLUSION ON)
set_source_files_properties(src/matching/block_product_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma"
                            SKIP_UNITY_BUILD_INCLUSION ON)
# The baseline variant renames Eigen's namespace too: batched, it would leave
# Eigen's include guard set for the files after it (which then see no Eigen).
set_source_files_properties(src/matching/block_product.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# Installed, the headers keep their src/-relative names under include/geodesc
# (cmake/geodesc_install.cmake); include/ itself for <geodesc/geodesc.h>.
target_include_directories(geodesc_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                           $<INSTALL_INTERFACE:include/geodesc> $<INSTALL_INTERFACE:include>)
target_include_directories(geodesc_core SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(geodesc_core PUBLIC
  ${OpenCV_LIBS} Eigen3::Eigen CGAL::CGAL SQLite::SQLite3
  nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX Threads::Threads ${HDF5_HL_LIBRARIES} ${HDF5_C_LIBRARIES})
# Build tree only: an installed package's users get no source-tree paths.
target_compile_definitions(geodesc_core PUBLIC
  $<BUILD_INTERFACE:GEODESC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}">
  GEODESC_VERSION="${PROJECT_VERSION}")
target_compile_options(geodesc_core PRIVATE -Wall -Wextra)
geodesc_unity(geodesc_core)

# --- geodesc: the LibTorch parts (network, describe, training) ---
file(GLOB GEODESC_TORCH_SOURCES CONFIGURE_DEPENDS
  src/network/*.cc src/frames/*.cc src/describe/*.cc src/training/*.cc src/pipeline/*.cc src/matching/torch/*.cc)
list(REMOVE_ITEM GEODESC_TORCH_SOURCES ${GEODESC_OPENCV_DESCRIBE_SOURCES}
     ${CMAKE_CURRENT_SOURCE_DIR}/src/frames/frame_method.cc)
add_library(geodesc STATIC ${GEODESC_TORCH_SOURCES})
set_target_properties(geodesc PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(geodesc PUBLIC geodesc_core ${TORCH_LIBRARIES})
target_compile_options(geodesc PRIVATE -Wall)
geodesc_unity(geodesc)

# --- the command-line program ---
file(GLOB GEODESC_APP_SOURCES CONFIGURE_DEPENDS apps/geodesc/*.cc)
add_executable(geodesc_cli ${GEODESC_APP_SOURCES})
set_target_properties(geodesc_cli PROPERTIES OUTPUT_NAME geodesc)
geodesc_unity(geodesc_cli)
# tcmalloc last: libtorch re-faults freed activations with glibc malloc (reference §5).
target_link_libraries(geodesc_cli PRIVATE geodesc CLI11::CLI11 ${TCMALLOC_LIB})
install(TARGETS geodesc_cli RUNTIME DESTINATION bin)
# The model files, their PCA side files (--dims), the project's frame networks (frames/*.pth) and their cards;
# not the training state kept beside them.
install(DIRECTORY models/ DESTINATION share/geodesc/models FILES_MATCHING PATTERN "*.gdm" PATTERN "*.gdv" PATTERN "*.pca"
        PATTERN "*.pth" PATTERN "README.md" PATTERN training-state EXCLUDE)
# The libraries, public headers and CMake package config (find_package(geodesc)).
include(cmake/geodesc_install.cmake)

if(GEODESC_PYTHON)
  add_subdirectory(python)
endif()

if(GEODESC_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
