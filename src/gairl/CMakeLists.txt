# One static library per layer; dependencies point down the list in docs/architecture.md.
# Sources are globbed per folder so adding a file needs no edit here.
# The layers named in GAIRL_REUSE_LAYERS are not compiled: their libraries are taken from the
# build tree GAIRL_REUSE_DIR (see the top-level CMakeLists.txt).
function(gairl_layer name)
  cmake_parse_arguments(L "" "" "DEPS" ${ARGN})
  if(name IN_LIST GAIRL_REUSE_LAYERS)
    set(lib ${GAIRL_REUSE_DIR}/src/gairl/libgairl_${name}.a)
    add_library(gairl_${name} STATIC IMPORTED GLOBAL)
    set_target_properties(gairl_${name} PROPERTIES IMPORTED_LOCATION ${lib})
    target_include_directories(gairl_${name} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(gairl_${name} INTERFACE ${L_DEPS})
    return()
  endif()
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cc)
  if(srcs)
    add_library(gairl_${name} STATIC ${srcs})
    if(name IN_LIST GAIRL_PYTHON_LAYERS)
      # Linked into the Python module (a shared object) as well as the executables. No semantic
      # interposition: inlining across a library's own functions stays as without -fPIC.
      set_target_properties(gairl_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
      target_compile_options(gairl_${name} PRIVATE -fno-semantic-interposition)
    endif()
    target_include_directories(gairl_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(gairl_${name} PUBLIC ${L_DEPS})
  else()
    add_library(gairl_${name} INTERFACE)
    target_include_directories(gairl_${name} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(gairl_${name} INTERFACE ${L_DEPS})
  endif()
endfunction()

gairl_layer(core DEPS Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt tomlplusplus::tomlplusplus)
get_target_property(core_imported gairl_core IMPORTED)
if(core_imported)
  set(core_scope INTERFACE)
else()
  set(core_scope PUBLIC)
endif()
target_compile_definitions(gairl_core ${core_scope}
  GAIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GAIRL_INSTALL_DATADIR="${CMAKE_INSTALL_PREFIX}/share/gairl")
gairl_layer(nn DEPS gairl_core)
gairl_layer(envs DEPS gairl_core gairl_mujoco box2d::box2d)
gairl_layer(rl DEPS gairl_nn gairl_envs tomlplusplus::tomlplusplus)
gairl_layer(imitation DEPS gairl_rl hdf5::hdf5)
gairl_layer(feedback DEPS gairl_nn gairl_envs gairl_core)
gairl_layer(pipeline DEPS gairl_imitation gairl_feedback Threads::Threads)
gairl_layer(experiment DEPS gairl_pipeline Threads::Threads)
gairl_layer(server DEPS gairl_experiment ZLIB::ZLIB)
# Only http_transport.cc includes Beast/Asio. It is compiled on its own, outside the unity batches
# (so the batch of the other server files builds beside it on the second core), and at -O0 in
# the sanitizer build: ASan + UBSan at -O1 -g1 took it 42 s of CPU, at -O0 -g1 20 s.
target_link_libraries(gairl_server PRIVATE Boost::headers)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/server/http_transport.cc PROPERTIES
  SKIP_UNITY_BUILD_INCLUSION ON)
if(GAIRL_SANITIZE)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/server/http_transport.cc PROPERTIES
    COMPILE_OPTIONS -O0)
endif()
# In the sanitizer build the nn layer's compute (networks, activations, losses, optimisers) is
# compiled without AddressSanitizer's instrumentation unless GAIRL_ASAN_NN is ON; UBSan and Eigen's
# bounds asserts stay on, and the safetensors parser (untrusted files) keeps ASan. Eigen's
# matrix-product kernel took 65-70 % of the ASan test run's samples; a resume test's CPU time fell
# from 24.1 s to ~4 s without it (docs/performance.md, "Where CI's time goes").
option(GAIRL_ASAN_NN "ASan-instrument the nn layer's compute in the sanitizer build" OFF)
if(GAIRL_SANITIZE AND TARGET gairl_nn AND NOT GAIRL_ASAN_NN)
  get_target_property(nn_imported gairl_nn IMPORTED)
  if(NOT nn_imported)
    target_compile_options(gairl_nn PRIVATE -fno-sanitize=address)
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/nn/safetensors.cc PROPERTIES
      COMPILE_OPTIONS -fsanitize=address SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
endif()
