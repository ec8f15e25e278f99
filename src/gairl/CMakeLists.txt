# One static library per layer; dependencies point down the list in docs/architecture.md.
# Sources are globbed per folder so adding a file needs no edit here.
function(gairl_layer name)
  cmake_parse_arguments(L "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cc)
  if(srcs)
    add_library(gairl_${name} STATIC ${srcs})
    target_include_directories(gairl_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(gairl_${name} PUBLIC ${L_DEPS})
  else()
    add_library(gairl_${name} INTERFACE)
    target_include_directories(gairl_${name} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(gairl_${name} INTERFACE ${L_DEPS})
  endif()
endfunction()

gairl_layer(core DEPS Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt tomlplusplus::tomlplusplus)
target_compile_definitions(gairl_core PUBLIC
  GAIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GAIRL_INSTALL_DATADIR="${CMAKE_INSTALL_PREFIX}/share/gairl")
gairl_layer(nn DEPS gairl_core)
gairl_layer(envs DEPS gairl_core gairl_mujoco box2d::box2d)
gairl_layer(rl DEPS gairl_nn gairl_envs tomlplusplus::tomlplusplus)
gairl_layer(imitation DEPS gairl_rl hdf5::hdf5)
gairl_layer(feedback DEPS gairl_nn gairl_core)
gairl_layer(pipeline DEPS gairl_imitation gairl_feedback)
gairl_layer(experiment DEPS gairl_pipeline Threads::Threads)
gairl_layer(server DEPS gairl_experiment)
# Only http_server.cc includes Beast/Asio.
target_link_libraries(gairl_server PRIVATE Boost::headers)
