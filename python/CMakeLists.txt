# The Python extension module hitrack._hitrack (pybind11) and the pure-Python
# part of the package (python/hitrack/*.py).
#
# The interpreter: Debian's /usr/bin/python3 (with python3-numpy) unless
# Python3_EXECUTABLE is given; another python3 earlier on PATH (a pyenv shim,
# say) may have no numpy, and the module must be built for the interpreter
# that imports it.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
endif()
find_package(Python3 3.8 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
# pybind11's own lookup must agree with the interpreter found above
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE FILEPATH "" FORCE)
find_package(pybind11 2.6 CONFIG REQUIRED)

pybind11_add_module(hitrack_python
  src/module.cpp
  src/bind_control.cpp
  src/bind_math.cpp
  src/bind_models.cpp
  src/bind_references.cpp
  src/bind_scenario.cpp
  src/bind_tasks.cpp
  src/run_log.cpp)
hitrack_target_warnings(hitrack_python)
target_link_libraries(hitrack_python PRIVATE hitrack_tools hitrack_study nlohmann_json::nlohmann_json)
target_include_directories(hitrack_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

# The package in the build tree: build/python/hitrack/ holds the extension and
# links to the sources of the pure-Python files, so PYTHONPATH=build/python
# imports the package as it will be installed, and edits of the .py files need
# no rebuild.
set(HITRACK_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python)
set_target_properties(hitrack_python PROPERTIES
  OUTPUT_NAME _hitrack
  LIBRARY_OUTPUT_DIRECTORY ${HITRACK_PYTHON_BUILD_DIR}/hitrack)
file(GLOB HITRACK_PYTHON_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/hitrack/*.py ${CMAKE_CURRENT_SOURCE_DIR}/hitrack/*.pyi
  ${CMAKE_CURRENT_SOURCE_DIR}/hitrack/py.typed)
file(MAKE_DIRECTORY ${HITRACK_PYTHON_BUILD_DIR}/hitrack)
foreach(f ${HITRACK_PYTHON_FILES})
  get_filename_component(fname ${f} NAME)
  file(CREATE_LINK ${f} ${HITRACK_PYTHON_BUILD_DIR}/hitrack/${fname} SYMBOLIC)
endforeach()

# Installed into the prefix's site directory as the interpreter names it
# (Debian: lib/python3.11/dist-packages, on sys.path for the prefix /usr/local;
# Debian's scheme prepends "local/" for that prefix, which is taken off here),
# finding the libraries it links through its RPATH.
if(NOT HITRACK_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
      "import sysconfig; p = sysconfig.get_path('platlib', vars={'platbase': '', 'base': ''}).lstrip('/'); print(p[len('local/'):] if p.startswith('local/') else p)"
    OUTPUT_VARIABLE hitrack_python_platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(HITRACK_PYTHON_INSTALL_DIR ${hitrack_python_platlib} CACHE PATH
    "Where the hitrack package is installed, relative to CMAKE_INSTALL_PREFIX")
endif()
# relative, so that `cmake --install --prefix P` works for any P
file(RELATIVE_PATH hitrack_python_to_libdir /${HITRACK_PYTHON_INSTALL_DIR}/hitrack /${CMAKE_INSTALL_LIBDIR})
set_target_properties(hitrack_python PROPERTIES INSTALL_RPATH "$ORIGIN/${hitrack_python_to_libdir}")
install(TARGETS hitrack_python LIBRARY DESTINATION ${HITRACK_PYTHON_INSTALL_DIR}/hitrack)
install(FILES ${HITRACK_PYTHON_FILES} DESTINATION ${HITRACK_PYTHON_INSTALL_DIR}/hitrack)
