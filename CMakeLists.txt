# gairl: GAN-Based Interactive Reinforcement Learning in C++.
cmake_minimum_required(VERSION 3.25)
project(gairl VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GAIRL_WERROR "Treat warnings as errors" ON)
option(GAIRL_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GAIRL_TESTS "Build the unit tests" ON)
option(GAIRL_BENCH "Build the benchmarks" ON)
option(GAIRL_APPS "Build the gairl command line" ON)
# Unity ("jumbo") builds: each target's sources are compiled in batches of 8 as one file, so the
# heavy headers (Eigen, nlohmann/json, toml++, GoogleTest) and their common instantiations are
# compiled once per batch instead of once per file. Measured on the 2-core machine: the ASan test
# build's compile CPU fell by about a third (1,175 s file by file). `make test`'s two builds are
# most of CI's time. -DGAIRL_UNITY=OFF compiles file by file (faster rebuilds after a one-file
# edit). Names at file scope (anonymous namespaces included) must be unique within a target.
option(GAIRL_UNITY "Unity builds: sources compiled in batches" ON)
set(GAIRL_UNITY_BATCH 8 CACHE STRING "Sources per unity batch")
if(GAIRL_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE ${GAIRL_UNITY_BATCH})
endif()

add_compile_options(-Wall -Wextra)
# GCC 12 reports false (maybe-)uninitialized warnings inside its own vector intrinsics when
# Eigen's vectorised code is inlined into ours (GCC bug 105593; AVX-512's `__m512 __Y = __Y;`
# under -march=native): not actionable here. This is the one place that says so; no source file
# repeats it. -Wuninitialized itself stays on in the portable build, which does not trigger it.
add_compile_options(-Wno-maybe-uninitialized)
# GCC 12's -Wrestrict misfires on std::string assignment and concatenation once enough is inlined
# (GCC bug 105329, fixed in 13): the unity build's -O3 triggers it inside libstdc++'s
# char_traits for plain `s = "r"` and `a + "." + b`. Not actionable in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(GAIRL_WERROR)
  add_compile_options(-Werror)
endif()
if(GAIRL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
# GAIRL_REUSE_LAYERS (layer names, e.g. "core;nn") links those layers' libraries from another
# build tree, GAIRL_REUSE_DIR, instead of compiling them: the ThreadSanitizer build of the server
# tests (`make test-tsan`) instruments only the layers whose objects the server's threads share
# and links the rest as the main build compiled them. The two must compile for the same
# instruction set (Eigen's inline allocation and alignment depend on it), so GAIRL_NATIVE and
# GAIRL_ARCH are taken from that tree.
set(GAIRL_REUSE_LAYERS "" CACHE STRING "Layers linked from GAIRL_REUSE_DIR instead of built")
set(GAIRL_REUSE_DIR "" CACHE PATH "Build tree whose layer libraries GAIRL_REUSE_LAYERS takes")
if(GAIRL_REUSE_LAYERS)
  load_cache(${GAIRL_REUSE_DIR} READ_WITH_PREFIX GAIRL_REUSED_ GAIRL_NATIVE GAIRL_ARCH)
  set(GAIRL_NATIVE ${GAIRL_REUSED_GAIRL_NATIVE} CACHE BOOL "as in GAIRL_REUSE_DIR" FORCE)
  set(GAIRL_ARCH "${GAIRL_REUSED_GAIRL_ARCH}" CACHE STRING "as in GAIRL_REUSE_DIR" FORCE)
endif()
# Code generation is fixed, not taken from the build machine, so that one seed gives the same
# numbers on every x86-64 machine that runs the build: -march=x86-64-v3 (AVX2, FMA, BMI1/2, F16C;
# Intel Haswell and AMD Zen onwards) for every target. GAIRL_NATIVE=ON switches to -march=native
# (measured speed-up and its cost in docs/performance.md): its numbers then depend on the CPU.
option(GAIRL_NATIVE "Optimise for the build machine's CPU (-march=native; CPU-dependent numbers)" OFF)
set(GAIRL_ARCH "x86-64-v3" CACHE STRING "-march= of the portable build (empty: the compiler's default)")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  if(GAIRL_NATIVE)
    add_compile_options(-march=native -Wno-uninitialized)  # bug 105593, see above
  elseif(GAIRL_ARCH)
    add_compile_options(-march=${GAIRL_ARCH})
    add_compile_definitions(GAIRL_FIXED_CODEGEN=1)  # tests/pipeline/golden_test.cc checks it
  endif()
  # No fused multiply-adds but those written as such (Eigen's kernels): GCC contracts a*b + c
  # only when optimising at -O2 and above, so without this the -O1 sanitizer build, the -O0 debug
  # build and Release would round differently and give different numbers for one seed.
  add_compile_options(-ffp-contract=off)
  # Eigen sizes the blocks of its matrix products from the CPU's cache sizes, read with cpuid at
  # run time; another block size adds the partial sums in another order and rounds differently
  # (a 100 x 1024 by 1024 x 100 float product differs in its last bits between 32 KiB and 48 KiB
  # of L1). Fixed sizes instead of cpuid, the same on every machine (values of a typical core).
  add_compile_definitions(EIGEN_NO_CPUID EIGEN_DEFAULT_L1_CACHE_SIZE=32768
                          EIGEN_DEFAULT_L2_CACHE_SIZE=1048576
                          EIGEN_DEFAULT_L3_CACHE_SIZE=33554432)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Debian's mujocoConfig.cmake names /usr/include/libqhull_r/, which no package installs; use the
# library and header directly.
find_library(MUJOCO_LIBRARY NAMES mujoco REQUIRED)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
add_library(gairl_mujoco INTERFACE)
target_link_libraries(gairl_mujoco INTERFACE ${MUJOCO_LIBRARY})
target_include_directories(gairl_mujoco SYSTEM INTERFACE ${MUJOCO_INCLUDE_DIR})
find_package(box2d REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)  # the live page's PNG frames (server/frame_image.cc)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# The server is Boost.Beast on Asio (header-only; docs/web.md says why); cpp-httplib is only the
# tests' HTTP client, an implementation independent of the server's.
find_package(Boost 1.74 REQUIRED CONFIG COMPONENTS headers)
if(GAIRL_TESTS)
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
endif()

# Where the program finds its data files (MJCF models, web page): next to the build tree when run
# from it, or under share/gairl when installed. Never an absolute path of this machine in the repo.
set(GAIRL_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# The Python module (python/: `import gairl`, docs/python.md) needs pybind11 and Python's headers
# (Debian: pybind11-dev, python3-dev). It is never built with a sanitizer: an instrumented
# extension needs the sanitizer runtime preloaded into python3 (LD_PRELOAD), which the tests'
# interpreter is not; so the ASan, TSan (GAIRL_REUSE_LAYERS) and fuzz builds leave it out.
option(GAIRL_PYTHON "Build the Python module gairl (pybind11) when pybind11 and Python are found" ON)
set(GAIRL_PYTHON_BUILT OFF)
if(GAIRL_PYTHON)
  if(GAIRL_SANITIZE OR GAIRL_REUSE_LAYERS OR CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    message(STATUS "gairl: Python module not built (sanitizer build)")
  else()
    # The interpreter whose NumPy the module uses: -DPython3_EXECUTABLE=… if given, else the
    # first of `python3` on PATH and Debian's own that imports numpy (a python3 earlier on PATH,
    # e.g. pyenv's, may lack Debian's python3-numpy).
    if(NOT Python3_EXECUTABLE)
      find_program(GAIRL_PATH_PYTHON3 python3)
      foreach(candidate ${GAIRL_PATH_PYTHON3} /usr/bin/python3)
        execute_process(COMMAND ${candidate} -c "import numpy" RESULT_VARIABLE numpy_rc
                        OUTPUT_QUIET ERROR_QUIET)
        if(numpy_rc EQUAL 0)
          set(Python3_EXECUTABLE ${candidate} CACHE FILEPATH "Python of the gairl module")
          break()
        endif()
      endforeach()
    endif()
    find_package(Python3 3.9 COMPONENTS Interpreter Development.Module NumPy)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.10 CONFIG QUIET)
    if(Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
      set(GAIRL_PYTHON_BUILT ON)
      # The layers the module links (python/CMakeLists.txt), compiled as position-independent
      # code so that a shared object can hold them.
      set(GAIRL_PYTHON_LAYERS core nn envs rl imitation feedback pipeline experiment server)
    else()
      message(STATUS "gairl: Python module not built: needs pybind11 >= 2.10 and a Python 3 "
                     "with its development files and NumPy (Debian: pybind11-dev python3-dev "
                     "python3-numpy; -DPython3_EXECUTABLE=… picks the interpreter; "
                     "-DGAIRL_PYTHON=OFF silences this)")
    endif()
  endif()
endif()

add_subdirectory(src/gairl)
if(GAIRL_PYTHON_BUILT)
  add_subdirectory(python)
endif()
if(GAIRL_APPS)
  add_subdirectory(apps)
endif()
if(GAIRL_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GAIRL_BENCH AND NOT GAIRL_SANITIZE)
  add_subdirectory(bench)
endif()

install(DIRECTORY src/gairl/envs/mujoco/assets/ DESTINATION share/gairl/mujoco OPTIONAL)
install(DIRECTORY web/ DESTINATION share/gairl/web OPTIONAL
        PATTERN node_modules EXCLUDE PATTERN "package*.json" EXCLUDE)
# Shipped demonstrators and datasets (find_data("data/demos/…")) and the presets.
install(DIRECTORY data/ DESTINATION share/gairl/data OPTIONAL)
install(DIRECTORY configs/ DESTINATION share/gairl/configs OPTIONAL)
