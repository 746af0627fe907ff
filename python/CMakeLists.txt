# The Python module `clshade` (pybind11): the extension `_clshade` and the package's Python files,
# laid out in ${PROJECT_BINARY_DIR}/python/clshade so that PYTHONPATH=build/python imports it.
# Debian's /usr/bin/python3 and its numpy (docs/PYTHON.md).
pybind11_add_module(clshade_python MODULE NO_EXTRAS
  src/module.cpp
  src/arrays.cpp
  src/renderer.cpp
  src/sequence.cpp)
set_target_properties(clshade_python PROPERTIES
  OUTPUT_NAME _clshade
  LIBRARY_OUTPUT_DIRECTORY ${CLSHADE_PYTHON_DIR}/clshade)
target_link_libraries(clshade_python PRIVATE clshade::tools nlohmann_json::nlohmann_json)

# The pure Python part, copied beside the extension whenever it changes.
set(CLSHADE_PYTHON_FILES __init__.py distributed.py _seq_worker.py)
set(copied "")
foreach(f ${CLSHADE_PYTHON_FILES})
  add_custom_command(
    OUTPUT ${CLSHADE_PYTHON_DIR}/clshade/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/clshade/${f} ${CLSHADE_PYTHON_DIR}/clshade/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/clshade/${f}
    VERBATIM)
  list(APPEND copied ${CLSHADE_PYTHON_DIR}/clshade/${f})
endforeach()
add_custom_target(clshade_python_files ALL DEPENDS ${copied})
add_dependencies(clshade_python clshade_python_files)

# Installed as <prefix>/${CLSHADE_PYTHON_INSTALL_DIR}/clshade (docs/PYTHON.md, "Installing").
if(CLSHADE_INSTALL)
  if(BUILD_SHARED_LIBS)  # <prefix>/lib/python3/dist-packages/clshade: the libraries four levels up
    set_target_properties(clshade_python PROPERTIES INSTALL_RPATH "$ORIGIN/../../../../${CMAKE_INSTALL_LIBDIR}")
  endif()
  install(TARGETS clshade_python LIBRARY DESTINATION ${CLSHADE_PYTHON_INSTALL_DIR}/clshade)
  foreach(f ${CLSHADE_PYTHON_FILES})
    install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/clshade/${f} DESTINATION ${CLSHADE_PYTHON_INSTALL_DIR}/clshade)
  endforeach()
endif()
