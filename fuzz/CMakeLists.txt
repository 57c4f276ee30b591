# libFuzzer targets for every reader of outside data (docs/RELIABILITY.md).
# A project of its own so that it builds with clang while the main build uses
# whatever compiler it likes, and without LibTorch: every reader fuzzed here is
# torch-free (model_file.cc lives in src/network but only parses bytes).
#
#   CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz -G Ninja -DGEODESC_FUZZ=ON
#   cmake --build build-fuzz
#
# scripts/fuzz.sh wraps this: build, make seed corpora with our own writers,
# replay the corpora (CI), or fuzz each target for N seconds.
cmake_minimum_required(VERSION 3.18)
project(geodesc_fuzz LANGUAGES CXX)

option(GEODESC_FUZZ "Build the libFuzzer targets (needs clang)" ON)
if(NOT GEODESC_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
get_filename_component(GEODESC_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json REQUIRED)

# UBSan findings abort (-fno-sanitize-recover) so that libFuzzer records them.
set(SANITIZE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
             -fno-omit-frame-pointer)

# The readers, compiled from the library's own sources with the sanitizers.
add_library(geodesc_readers STATIC
  ${GEODESC_ROOT}/src/util/atomic_file.cc
  ${GEODESC_ROOT}/src/util/cpu_features.cc
  ${GEODESC_ROOT}/src/util/shipped_files.cc
  ${GEODESC_ROOT}/src/image/image_io.cc
  ${GEODESC_ROOT}/src/image/scale_space.cc
  ${GEODESC_ROOT}/src/features/feature_set.cc
  ${GEODESC_ROOT}/src/features/feature_file.cc
  ${GEODESC_ROOT}/src/features/patch_sampler.cc
  ${GEODESC_ROOT}/src/frames/frame_method.cc
  ${GEODESC_ROOT}/src/matching/match_file.cc
  ${GEODESC_ROOT}/src/retrieval/vlad.cc
  ${GEODESC_ROOT}/src/dataset/scene_dataset.cc
  ${GEODESC_ROOT}/src/colmap/camera.cc
  ${GEODESC_ROOT}/src/colmap/sparse_model.cc
  ${GEODESC_ROOT}/src/colmap/database.cc
  ${GEODESC_ROOT}/src/matching/homography_io.cc
  ${GEODESC_ROOT}/src/matching/match_visualization.cc
  ${GEODESC_ROOT}/src/evaluation/hpatches_dataset.cc
  ${GEODESC_ROOT}/src/evaluation/hpatches_csv.cc
  ${GEODESC_ROOT}/src/network/model_file.cc
  ${GEODESC_ROOT}/src/network/torch_state_dict.cc)
target_include_directories(geodesc_readers PUBLIC ${GEODESC_ROOT}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(geodesc_readers PUBLIC ${SANITIZE})
target_link_libraries(geodesc_readers PUBLIC
  ${OpenCV_LIBS} Eigen3::Eigen SQLite::SQLite3 nlohmann_json::nlohmann_json)

set(FUZZ_TARGETS model_file feature_file scene_index patch_file sparse_binary sparse_text
                 colmap_database homography image_decode hpatches torch_state_dict match_file vlad_codebook)
foreach(t IN LISTS FUZZ_TARGETS)
  add_executable(fuzz_${t} ${t}_fuzz.cc)
  target_link_libraries(fuzz_${t} PRIVATE geodesc_readers)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# Writes the seed corpora with the project's own writers (no fuzzer main).
add_executable(make_seed_corpora make_seed_corpora.cc)
target_link_libraries(make_seed_corpora PRIVATE geodesc_readers)
target_link_options(make_seed_corpora PRIVATE -fsanitize=address,undefined)
