# The Python module `vdbnoise` (pybind11): python/vdbnoise/ (the package) and python/src/ (its
# compiled part vdbnoise._vdbnoise), assembled in the build's python/ folder so that
# PYTHONPATH=build/python imports it. Debian's pybind11-dev, python3-numpy and python3-openvdb
# serve /usr/bin/python3 (3.11), the interpreter Blender runs too, so it is the default.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
if(Python_FOUND)
  find_package(pybind11 CONFIG)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(WARNING "vdbnoise: Python 3 or pybind11 not found (scripts/setup.sh installs "
                  "pybind11-dev); the Python module is not built")
  return()
endif()

set(VDBNOISE_PYTHON_DIR "${CMAKE_CURRENT_BINARY_DIR}" CACHE INTERNAL "")
pybind11_add_module(vdbnoise_python MODULE NO_EXTRAS src/Module.cc src/Points.cc src/Scenes.cc)
target_link_libraries(vdbnoise_python PRIVATE vdbnoise::vdbnoise vdbnoise_options)
set_target_properties(vdbnoise_python PROPERTIES
  OUTPUT_NAME _vdbnoise
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/vdbnoise")

# The pure-Python part, copied beside the compiled module (a change re-runs the copy).
set(vdbnoise_python_files __init__.py __init__.pyi py.typed)
foreach(file ${vdbnoise_python_files})
  configure_file(vdbnoise/${file} "${CMAKE_CURRENT_BINARY_DIR}/vdbnoise/${file}" COPYONLY)
endforeach()

# Installed under the prefix's site directory, as the interpreter lays it out (Debian:
# lib/python3/dist-packages); the module finds the libraries in the prefix's libdir.
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import sys; print(sys.prefix)"
                OUTPUT_VARIABLE vdbnoise_python_prefix OUTPUT_STRIP_TRAILING_WHITESPACE)
file(RELATIVE_PATH vdbnoise_site "${vdbnoise_python_prefix}" "${Python_SITEARCH}")
set(VDBNOISE_PYTHON_INSTALL_DIR "${vdbnoise_site}" CACHE STRING
    "Python site directory relative to the install prefix")
file(RELATIVE_PATH vdbnoise_rpath "/prefix/${VDBNOISE_PYTHON_INSTALL_DIR}/vdbnoise"
     "/prefix/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(vdbnoise_python PROPERTIES INSTALL_RPATH "$ORIGIN/${vdbnoise_rpath}")
install(TARGETS vdbnoise_python LIBRARY DESTINATION "${VDBNOISE_PYTHON_INSTALL_DIR}/vdbnoise")
foreach(file ${vdbnoise_python_files})
  install(FILES vdbnoise/${file} DESTINATION "${VDBNOISE_PYTHON_INSTALL_DIR}/vdbnoise")
endforeach()

# C++ reference timing for bench_points.py: evaluateBatch per point.
if(VDBNOISE_BUILD_BENCH)
  add_executable(vdbnoise_python_bench BenchPoints.cc)
  target_link_libraries(vdbnoise_python_bench PRIVATE vdbnoise::core vdbnoise_options)
endif()

# pytest, against the CLI and tests/data's pbrt references.
if(VDBNOISE_BUILD_TESTS AND TARGET vdbnoise_cli)
  add_test(NAME PythonModule
           COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                   "${CMAKE_CURRENT_SOURCE_DIR}/tests")
  set(environment "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
                  "VDBNOISE_CLI=$<TARGET_FILE:vdbnoise_cli>"
                  "VDBNOISE_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data")
  set_tests_properties(PythonModule PROPERTIES LABELS python ENVIRONMENT "${environment}")
endif()

# The Blender add-on vdbnoise_blender (python/blender/): build/blender/vdbnoise_blender.zip holds
# it with the module and the libraries inside (the module's build run path includes $ORIGIN).
set_property(TARGET vdbnoise_python APPEND PROPERTY BUILD_RPATH "$ORIGIN")
set(vdbnoise_blender_zip "${PROJECT_BINARY_DIR}/blender/vdbnoise_blender.zip")
file(GLOB vdbnoise_blender_sources CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/blender/vdbnoise_blender/*.py")
add_custom_command(
  OUTPUT "${vdbnoise_blender_zip}"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${PROJECT_BINARY_DIR}/blender"
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/blender/make_zip.py"
          "${vdbnoise_blender_zip}" "${CMAKE_CURRENT_SOURCE_DIR}/blender/vdbnoise_blender"
          "${CMAKE_CURRENT_BINARY_DIR}/vdbnoise" "$<TARGET_FILE:vdbnoise>"
          "$<TARGET_FILE:vdbnoise_core>"
  DEPENDS vdbnoise_python vdbnoise vdbnoise_core ${vdbnoise_blender_sources}
          "${CMAKE_CURRENT_SOURCE_DIR}/blender/make_zip.py"
  COMMENT "Packing ${vdbnoise_blender_zip}")
add_custom_target(vdbnoise_blender_zip ALL DEPENDS "${vdbnoise_blender_zip}")

# Headless Blender: installs the zip into a fresh user scripts folder, enables it, runs the
# operator, checks object, grids, material and a render (label blender, as tests/ Blender tests).
if(VDBNOISE_BUILD_TESTS)
  find_program(BLENDER_EXECUTABLE blender)
  if(BLENDER_EXECUTABLE)
    set(addon_home "${PROJECT_BINARY_DIR}/blender/addon-test")
    set(addon_env "BLENDER_USER_SCRIPTS='${addon_home}/scripts'"
                  "BLENDER_USER_CONFIG='${addon_home}/config'")
    set(addon_blender "'${BLENDER_EXECUTABLE}' -b --factory-startup --python-exit-code 1"
                      "-P '${CMAKE_CURRENT_SOURCE_DIR}/blender/test_addon.py'"
                      "-- '${vdbnoise_blender_zip}'")
    list(JOIN addon_env " " addon_env)
    list(JOIN addon_blender " " addon_blender)
    add_test(NAME Blender.Addon
             COMMAND sh -c "rm -rf '${addon_home}' && mkdir -p '${addon_home}/scripts' \
'${addon_home}/config' && ${addon_env} ${addon_blender}")
  else()
    add_test(NAME Blender.Addon
             COMMAND sh -c "echo 'blender not found: run scripts/setup.sh --with-blender' >&2; exit 1")
  endif()
  set_tests_properties(Blender.Addon PROPERTIES LABELS blender TIMEOUT 600)
endif()
