find_package(GTest REQUIRED)
include(GoogleTest)

# Helpers shared by the tests: synthetic images and scenes with known geometry.
file(GLOB TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS support/*.cc)
add_library(geodesc_test_support STATIC ${TEST_SUPPORT_SOURCES})
target_include_directories(geodesc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(geodesc_test_support PUBLIC geodesc_core GTest::gtest)

# One test binary per pipeline stage: tests/<stage>/*_test.cc.
set(CORE_STAGES util image features matching retrieval colmap sfm dataset evaluation)
set(TORCH_STAGES network frames describe training pipeline matching/torch cli)
foreach(stage IN LISTS CORE_STAGES TORCH_STAGES)
  file(GLOB stage_sources CONFIGURE_DEPENDS ${stage}/*_test.cc)
  if(NOT stage_sources)
    continue()
  endif()
  string(REPLACE "/" "_" tests ${stage}_tests)  # matching/torch -> matching_torch_tests
  add_executable(${tests} ${stage_sources})
  if(stage IN_LIST TORCH_STAGES)
    target_link_libraries(${tests} PRIVATE geodesc geodesc_test_support GTest::gtest_main ${TCMALLOC_LIB})
  else()
    target_link_libraries(${tests} PRIVATE geodesc_core geodesc_test_support GTest::gtest_main)
  endif()
  target_compile_definitions(${tests} PRIVATE
    GEODESC_CLI_PATH="$<TARGET_FILE:geodesc_cli>"
    GEODESC_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
  geodesc_unity(${tests})
  gtest_discover_tests(${tests} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# The CPU-specific tests once more with every optional CPU feature hidden
# from geodesc and oneDNN capped at AVX2, as on a Zen 2 CPU: the fallbacks run
# in CI on any machine (docs/RELIABILITY.md, "CPU features"). One ctest entry
# per binary: ctest's ENVIRONMENT property cannot carry two variables through
# gtest_discover_tests.
foreach(tests util_tests features_tests matching_tests network_tests training_tests)
  add_test(NAME cpu_fallback.${tests}
    COMMAND env GEODESC_CPU_DISABLE=all ONEDNN_MAX_CPU_ISA=AVX2 $<TARGET_FILE:${tests}>
      "--gtest_filter=CpuFeatures.*:*Simd*:*CpuFallback*:*Bf16*:StepBenchmark.*:BackendTest.*")
  set_tests_properties(cpu_fallback.${tests} PROPERTIES TIMEOUT 600)
endforeach()
if(TARGET cli_tests)
  add_dependencies(cli_tests geodesc_cli)
endif()

# Small tools for scripts (scripts/kill_tests.sh): the synthetic scene as PNGs.
add_executable(make_synthetic_scene tools/make_synthetic_scene.cc)
target_link_libraries(make_synthetic_scene PRIVATE geodesc_test_support)

# The installed C++ package: install this build into a scratch prefix, build a
# consumer project against it with find_package(geodesc), run it.
add_test(NAME install.consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_consumer_test.sh ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/install_consumer)
set_tests_properties(install.consumer PROPERTIES TIMEOUT 600)

# The Python module (tests/python, pytest from python3-pytest), against this
# build's module and CLI.
if(TARGET geodesc_python)
  add_test(NAME python.pytest
    COMMAND ${GEODESC_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GEODESC_CLI=$<TARGET_FILE:geodesc_cli>;GEODESC_SYNTHETIC_SCENE=$<TARGET_FILE:make_synthetic_scene>;PYTHONDONTWRITEBYTECODE=1")
  # The README's quick start as written, in a scratch clone against this build
  # (its reconstruction step skipped, exit 77, where ../shared is absent).
  add_test(NAME readme.quickstart
    COMMAND ${GEODESC_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_quickstart.py)
  set_tests_properties(readme.quickstart PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77
    ENVIRONMENT "GEODESC_BUILD_DIR=${CMAKE_BINARY_DIR};GEODESC_PYTHON=${GEODESC_PYTHON_EXECUTABLE};PYTHONDONTWRITEBYTECODE=1")
  # The README's table against SIFT, figure by figure, against the result files it names.
  add_test(NAME readme.figures
    COMMAND ${GEODESC_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_figures.py)
  # docs/TRAINING.md's walkthrough as written (paths and step counts substituted) on a small real scene,
  # prepare to match; skipped (exit 77), with the reason, where ../shared is absent.
  add_test(NAME docs.training_walkthrough
    COMMAND ${GEODESC_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/training_walkthrough.py)
  set_tests_properties(docs.training_walkthrough PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77
    ENVIRONMENT "GEODESC_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()

# scripts/slurm on a one-node Slurm cluster started on localhost by the test
# (munged, slurmctld, slurmd from Debian); skipped, with the reason, where the
# daemons cannot run.
add_test(NAME slurm.cluster
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_cluster_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(slurm.cluster PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
