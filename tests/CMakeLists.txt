# One GoogleTest executable per layer: tests/<layer>/*_test.cc mirror src/gairl/<layer>/.
find_package(GTest REQUIRED)
include(GoogleTest)

# `make test` builds these and the command line, not the benchmarks.
add_custom_target(gairl_all_tests)

# Each test binary's tests are CTest tests labelled with its layer (`apps` for the command line's),
# so that CTest ends with each label's time. The tests named *Learns* (learning-threshold runs,
# 10-90 s each in Release) are discovered apart, labelled <layer>-learns (one label: the
# discovered tests' properties cannot hold a list), with a COST above every other test: `ctest -j`
# starts them first (its order when it has no timings of an earlier run) instead of ending on one
# of them; `ctest -LE learns` leaves them out, `ctest -L rl` runs all of rl's.
function(gairl_discover_tests target label)
  gtest_discover_tests(${target} TEST_FILTER "-*Learns*"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 900 LABELS ${label})
  gtest_discover_tests(${target} TEST_FILTER "*Learns*"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 900 LABELS ${label}-learns COST 1000)
endfunction()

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
    gairl_discover_tests(gairl_${layer}_tests ${layer})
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
  gairl_discover_tests(gairl_apps_tests apps)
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
