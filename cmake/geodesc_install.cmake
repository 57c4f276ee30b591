# `cmake --install build --prefix P`: the two static libraries, the headers of
# the public interface (src/geodesc.h and what it includes, not the internals)
# and a CMake package config, so that a program can
#   find_package(geodesc CONFIG REQUIRED)
#   target_link_libraries(app geodesc::geodesc)
# LibTorch, OpenCV and the rest stay the system's (found again by the config).
include(CMakePackageConfigHelpers)

# The umbrella header's include closure (checked by the install-consumer test:
# a header missing here fails its build).
set(GEODESC_PUBLIC_HEADERS
  colmap/camera.h colmap/database.h
  describe/domain_pooling.h describe/feature_extractor.h describe/quantize.h describe/view_synthesis_options.h
  features/feature_file.h features/feature_set.h features/hloc_feature_file.h features/keypoint.h
  features/affine_shape.h features/patch_sampler.h features/sift_detector.h
  frames/frame_estimator.h frames/frame_method.h
  image/image_io.h image/scale_space.h
  matching/geometric_verification.h matching/guided_matching.h matching/homography_io.h matching/pair_gate.h
  matching/match_visualization.h
  matching/matcher.h matching/pair_matcher.h matching/torch/device_neighbours.h
  network/descriptor_network.h network/model_file.h
  pipeline/colmap_export.h
  util/error.h util/hdf5_writer.h util/progress.h)
foreach(header IN LISTS GEODESC_PUBLIC_HEADERS)
  get_filename_component(dir ${header} DIRECTORY)
  install(FILES src/${header} DESTINATION include/geodesc/${dir} COMPONENT dev)
endforeach()
install(FILES src/geodesc.h DESTINATION include/geodesc COMPONENT dev)

install(TARGETS geodesc geodesc_core EXPORT geodescTargets
  ARCHIVE DESTINATION lib COMPONENT dev
  INCLUDES DESTINATION include)
install(EXPORT geodescTargets NAMESPACE geodesc:: DESTINATION lib/cmake/geodesc COMPONENT dev)
configure_package_config_file(cmake/geodescConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/geodescConfig.cmake
  INSTALL_DESTINATION lib/cmake/geodesc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/geodescConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geodescConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/geodescConfigVersion.cmake
  DESTINATION lib/cmake/geodesc COMPONENT dev)
