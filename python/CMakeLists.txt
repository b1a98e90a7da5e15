# The `patina` Python module (docs/python.md): python/patina/*.py and the C++ part _patina,
# assembled in build/python/patina so that `PYTHONPATH=build/python` imports it. Built when
# pybind11 (Debian pybind11-dev) and the Python headers (python3-dev) are found; the tests
# register tests/python either way and fail, naming the missing package, when it was not built.
# The Debian packages (python3-numpy, python3-pytest) belong to the system interpreter: prefer
# it to one earlier on PATH (pyenv) unless Python3_EXECUTABLE is given.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
endif()
set(PATINA_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set(PATINA_PYTHON_BUILT OFF PARENT_SCOPE)
if(pybind11_FOUND)
  # the module is a shared object: the static libraries it links are compiled position
  # independent (Debian's GCC makes PIE executables anyway, so the programs do not change)
  set_target_properties(patina_framework patina_geometry patina_nodes PROPERTIES POSITION_INDEPENDENT_CODE ON)
  pybind11_add_module(patina_python MODULE NO_EXTRAS ${CMAKE_CURRENT_SOURCE_DIR}/module.cpp ${CMAKE_CURRENT_SOURCE_DIR}/values.cpp)
  target_compile_options(patina_python PRIVATE ${PATINA_WARNINGS})
  target_link_libraries(patina_python PRIVATE patina_nodes)
  set_target_properties(patina_python PROPERTIES OUTPUT_NAME _patina LIBRARY_OUTPUT_DIRECTORY ${PATINA_PYTHON_DIR}/patina)
  # the pure-Python part beside it (copied at build time, so edits reach build/python)
  file(GLOB PATINA_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/patina/*.py)
  foreach(src ${PATINA_PYTHON_SOURCES})
    get_filename_component(name ${src} NAME)
    list(APPEND PATINA_PYTHON_COPIES ${PATINA_PYTHON_DIR}/patina/${name})
    add_custom_command(OUTPUT ${PATINA_PYTHON_DIR}/patina/${name} DEPENDS ${src}
      COMMAND ${CMAKE_COMMAND} -E copy ${src} ${PATINA_PYTHON_DIR}/patina/${name})
  endforeach()
  add_custom_target(patina_python_files ALL DEPENDS ${PATINA_PYTHON_COPIES})
  add_dependencies(patina_python patina_python_files patina_image_oiio)
  # the image plugin beside the module, where framework/plugin.cpp looks for it
  add_custom_command(TARGET patina_python POST_BUILD COMMAND ${CMAKE_COMMAND} -E copy_if_different
    $<TARGET_FILE:patina_image_oiio> ${PATINA_PYTHON_DIR}/patina/)
  set(PATINA_PYTHON_BUILT ON PARENT_SCOPE)
  set(PATINA_PYTHON_EXE ${Python3_EXECUTABLE} PARENT_SCOPE)
else()
  message(WARNING "pybind11 or the Python headers not found (Debian: pybind11-dev python3-dev): "
                  "the Python module is not built and the python test fails")
endif()
