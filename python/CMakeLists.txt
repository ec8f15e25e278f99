# The Python package gairl (docs/python.md): the compiled module _gairl (pybind11; two binding
# files over the gairl libraries, no logic of their own beyond conversion) and the pure-Python
# files of python/gairl/, both put into BUILD/python/gairl/, so that
#   PYTHONPATH=build/Release/python python3 -c "import gairl"
# works from the build tree.
set(GAIRL_PY_OUT ${PROJECT_BINARY_DIR}/python/gairl)
file(GLOB gairl_py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gairl/*.py)

# NO_EXTRAS: no link-time optimisation and no stripping (a quicker build; CI's time is short).
pybind11_add_module(_gairl MODULE NO_EXTRAS bindings.cc bindings_data.cc
                    bindings_custom_env.cc bindings_render.cc bindings_train.cc
                    bindings_experiment.cc bindings_serve.cc step_pool.cc)
target_include_directories(_gairl PRIVATE ${PROJECT_SOURCE_DIR})
# gairl_server (gairl.serve) pulls in gairl_experiment (gairl.sweep, gairl.report) and the
# layers below it: GAIRL_PYTHON_LAYERS.
target_link_libraries(_gairl PRIVATE gairl_server)
# The binding files compiled one by one (two at a time on two cores), not as one unity batch.
set_target_properties(_gairl PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${GAIRL_PY_OUT} UNITY_BUILD OFF)

add_custom_target(gairl_python_package ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GAIRL_PY_OUT}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${gairl_py_sources} ${GAIRL_PY_OUT}
  DEPENDS ${gairl_py_sources}
  COMMENT "Copying the gairl Python package into ${GAIRL_PY_OUT}")
add_dependencies(_gairl gairl_python_package)
