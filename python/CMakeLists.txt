# The Python module: python/mmrel (the package) with the compiled extension mmrel._mmrel. In the build
# tree the package is build/<preset>/python/mmrel, so PYTHONPATH=build/release/python imports it.
# NO_EXTRAS: no LTO (the work is in the static libraries, built without it) and no strip step.
pybind11_add_module(_mmrel MODULE NO_EXTRAS src/module.cpp)
target_link_libraries(_mmrel PRIVATE mmrel_mc mmrel_validation mmrel_warnings)
set(MMREL_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/mmrel)
set_target_properties(_mmrel PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MMREL_PYTHON_PACKAGE_DIR})
set(MMREL_PYTHON_SOURCES mmrel/__init__.py mmrel/_arguments.py mmrel/_mmrel.pyi mmrel/py.typed)
foreach(file ${MMREL_PYTHON_SOURCES})
  configure_file(${file} ${CMAKE_CURRENT_BINARY_DIR}/${file} COPYONLY)
endforeach()

# Installed into the interpreter's own packages folder under the prefix (Debian: dist-packages, which
# Debian's python3 searches under /usr/local and /usr).
if(Python3_SITEARCH MATCHES "dist-packages")
  set(site_folder dist-packages)
else()
  set(site_folder site-packages)
endif()
set(MMREL_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${site_folder}
    CACHE STRING "Where cmake --install puts the mmrel package, relative to the prefix")
install(TARGETS _mmrel LIBRARY DESTINATION ${MMREL_PYTHON_INSTALL_DIR}/mmrel)
foreach(file ${MMREL_PYTHON_SOURCES})
  install(FILES ${file} DESTINATION ${MMREL_PYTHON_INSTALL_DIR}/mmrel)
endforeach()

if(MMREL_BUILD_TESTS)
  file(GLOB MMREL_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test ${MMREL_PYTHON_TESTS})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME Python.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test})
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};MMREL_CLI=$<TARGET_FILE:mmrel>;MMREL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
