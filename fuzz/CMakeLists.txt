# libFuzzer targets of gairl's readers of untrusted input: a project of its own, built by clang
# (the main build is g++) into its own folder: `make fuzz-build`, or
#   CC=clang-14 CXX=clang++-14 cmake -S fuzz -B build/fuzz && cmake --build build/fuzz
# Only the library sources the targets call are compiled (listed below, not the layers' globs),
# with -O1 -g1: the build is part of `make test` and CI's budget (docs/performance.md). When a
# source starts calling another file, add that file here. UBSan's vptr check is off: it needs the
# type_info of every class seen. envs/env.cc holds gairl::Env's (server/frame_image.cc's
# dynamic_cast of an Env needs it); it pulls in no environment.
cmake_minimum_required(VERSION 3.25)
project(gairl_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): configure with CXX=clang++-14")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Fuzz CACHE STRING "Build type (flags are set below)" FORCE)
endif()
get_filename_component(GAIRL_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)

# Warnings are shown, not errors: the g++ build holds the code to -Werror, and a warning only
# clang gives must not stop the tests.
set(GAIRL_FUZZ_OPT -O1 CACHE STRING "Optimisation of the fuzz build")
add_compile_options(${GAIRL_FUZZ_OPT} -g1 -Wall -Wextra -Wno-unknown-warning-option
                    -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr
                    -fno-sanitize-recover=all)
add_link_options(-fsanitize=fuzzer,address,undefined -fno-sanitize=vptr)

set(src ${GAIRL_ROOT}/src/gairl)
add_library(gairl_fuzz_code STATIC
  ${src}/core/json_file.cc ${src}/core/settings.cc ${src}/core/config_file.cc
  ${src}/core/space.cc ${src}/core/rng.cc ${src}/core/sha256.cc ${src}/core/setting_limits.cc
  ${src}/core/paths.cc ${src}/core/durable_lines.cc
  ${src}/nn/safetensors.cc ${src}/nn/tensor.cc ${src}/nn/mlp.cc ${src}/nn/activation.cc
  ${src}/nn/init.cc
  ${src}/feedback/feedback_log.cc ${src}/feedback/feedback_event.cc ${src}/feedback/credit.cc
  ${src}/feedback/simulated_trainer.cc ${src}/feedback/outcome.cc ${src}/feedback/oracle.cc
  ${src}/feedback/feedback_replay.cc ${src}/feedback/feedback_record.cc
  ${src}/imitation/dataset_metadata.cc ${src}/imitation/dataset.cc ${src}/imitation/hdf5_io.cc
  ${src}/envs/env.cc ${src}/envs/scene.cc ${src}/envs/task_profile.cc ${src}/envs/custom_envs.cc
  ${src}/server/web_feedback.cc ${src}/server/live_session.cc ${src}/server/part_texts.cc
  ${src}/server/live_session_pace.cc ${src}/server/live_session_frame.cc
  ${src}/server/session_clock.cc ${src}/server/shown_log.cc ${src}/server/frame_image.cc)
target_include_directories(gairl_fuzz_code PUBLIC ${GAIRL_ROOT}/src)
# core/paths.cc finds shipped data beside the sources (dataset_metadata checks their digests).
target_compile_definitions(gairl_fuzz_code PRIVATE GAIRL_SOURCE_DIR="${GAIRL_ROOT}"
                           GAIRL_INSTALL_DATADIR="${CMAKE_INSTALL_PREFIX}/share/gairl")
# Most of the build's time is the headers and their template instantiations, compiled again in
# every source (at -O0 the build was only 16 % shorter than at -O1): the library's sources are
# compiled in unity batches of 10 (CPU 229 s → 163 s on the loaded 2-core machine; names at file
# scope must be unique across these sources) and the heavy headers are precompiled once.
set_target_properties(gairl_fuzz_code PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 10)
target_precompile_headers(gairl_fuzz_code PRIVATE <nlohmann/json.hpp> <toml++/toml.h>
                          <Eigen/Core> <fmt/format.h> <filesystem> <map> <string> <vector>)
target_link_libraries(gairl_fuzz_code PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt
                      tomlplusplus::tomlplusplus hdf5::hdf5 ZLIB::ZLIB)

set(GAIRL_FUZZ_TARGETS settings safetensors feedback_log dataset_metadata feedback_body
    control_body)
foreach(t ${GAIRL_FUZZ_TARGETS})
  add_executable(fuzz_${t} ${t}_fuzz.cc)
  target_link_libraries(fuzz_${t} PRIVATE gairl_fuzz_code)
  target_precompile_headers(fuzz_${t} REUSE_FROM gairl_fuzz_code)
endforeach()
