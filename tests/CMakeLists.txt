# One GoogleTest executable per layer: tests/<layer>/*_test.cc mirror src/gairl/<layer>/.
find_package(GTest REQUIRED)
include(GoogleTest)

# `make test` builds these and the command line, not the benchmarks.
add_custom_target(gairl_all_tests)

foreach(layer core nn envs rl imitation feedback pipeline experiment server)
  file(GLOB_RECURSE tsrcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*_test.cc)
  if(tsrcs)
    add_executable(gairl_${layer}_tests ${tsrcs})
    target_link_libraries(gairl_${layer}_tests PRIVATE gairl_${layer} GTest::gtest GTest::gtest_main)
    add_dependencies(gairl_all_tests gairl_${layer}_tests)
    if(GAIRL_SANITIZE)
      # The sanitizer build compiles the test files (not the libraries) without optimisation:
      # the tests' own code is light, and -O0 cut their compile time by about 40 %, which keeps
      # `make test` inside CI's budget.
      target_compile_options(gairl_${layer}_tests PRIVATE -O0)
    endif()
    target_compile_definitions(gairl_${layer}_tests PRIVATE
      GAIRL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
    if(layer STREQUAL "server")
      target_link_libraries(gairl_server_tests PRIVATE PkgConfig::HTTPLIB)
    endif()
    gtest_discover_tests(gairl_${layer}_tests
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      DISCOVERY_TIMEOUT 60
      PROPERTIES TIMEOUT 900)
  endif()
endforeach()

# The command line (apps/): tests that run the built gairl executable.
if(GAIRL_APPS)
  add_executable(gairl_apps_tests ${CMAKE_CURRENT_SOURCE_DIR}/apps/cli_test.cc)
  target_link_libraries(gairl_apps_tests PRIVATE gairl_pipeline GTest::gtest GTest::gtest_main)
  target_compile_definitions(gairl_apps_tests PRIVATE GAIRL_EXE="$<TARGET_FILE:gairl>")
  if(GAIRL_SANITIZE)
    target_compile_options(gairl_apps_tests PRIVATE -O0)
  endif()
  add_dependencies(gairl_apps_tests gairl)
  add_dependencies(gairl_all_tests gairl_apps_tests)
  gtest_discover_tests(gairl_apps_tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 900)
endif()

# The Python module's tests (tests/python/, pytest): built and run with the others when the
# module is (GAIRL_PYTHON_BUILT, top-level CMakeLists.txt), never in the sanitizer builds. A run
# that collects no test exits with 5, which CTest counts as a failure like any non-zero status.
if(TARGET _gairl)
  add_dependencies(gairl_all_tests _gairl gairl_python_package)
  set(gairl_py_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" PYTHONDONTWRITEBYTECODE=1)
  if(GAIRL_APPS)
    list(APPEND gairl_py_env "GAIRL_CLI=$<TARGET_FILE:gairl>")
  endif()
  add_test(NAME python
    COMMAND ${Python3_EXECUTABLE} -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/python -q
            -p no:cacheprovider
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python PROPERTIES ENVIRONMENT "${gairl_py_env}" LABELS python
                       TIMEOUT 900)
endif()
