# Run by CTest: install mmrel, build examples/consumer with find_package(mmrel), run it.
set(prefix "${BUILD_DIR}/consumer-prefix")
set(build "${BUILD_DIR}/consumer-build")
file(REMOVE_RECURSE "${prefix}" "${build}")
function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "step failed (${result}): ${ARGN}")
  endif()
endfunction()
step(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
# The installed headers stand alone: no private (detail/) header is installed, and every mmrel header an
# installed header includes is installed too, so the public API pulls in no kernel internals.
file(GLOB_RECURSE installed RELATIVE "${prefix}/include" "${prefix}/include/mmrel/*")
foreach(header ${installed})
  if(header MATCHES "/detail/" OR header MATCHES "/(kernel|stream|block_runner)\\.hpp$")
    message(FATAL_ERROR "a private header is installed: ${header}")
  endif()
  file(STRINGS "${prefix}/include/${header}" includes REGEX "^#include \"mmrel/")
  foreach(line ${includes})
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" included "${line}")
    if(NOT EXISTS "${prefix}/include/${included}")
      message(FATAL_ERROR "${header} includes ${included}, which is not installed")
    endif()
  endforeach()
endforeach()
list(LENGTH installed count)
message(STATUS "${count} installed headers, each including installed headers only")
step(${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/consumer" -B "${build}" -G "${GENERATOR}"
     -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
     # the same instrumentation as the libraries (the asan preset)
     "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
step(${CMAKE_COMMAND} --build "${build}")
step("${build}/consumer" "${SOURCE_DIR}/examples/paper-section-4.json")
step("${build}/legacy_paths" "${SOURCE_DIR}/examples/paper-section-4.json")
# The installed Python package imports from the prefix alone.
if(PYTHON)
  step(${CMAKE_COMMAND} -E env "PYTHONPATH=${prefix}/${PYTHON_DIR}" ${PYTHON} -c
       "import sys, mmrel; assert mmrel.__file__.startswith(sys.argv[1]), mmrel.__file__; r = mmrel.verify(mmrel.default_scenario(), samples=1 << 16); print(mmrel.__file__, r.figures[0])"
       "${prefix}")
endif()
