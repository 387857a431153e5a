# The consumer_package test (tests/CMakeLists.txt), run with cmake -P:
# installs the "runtime" component of BUILD_DIR into WORK_DIR/prefix, builds
# this folder's project against that prefix alone and runs it on MODEL; fails
# if a header of RUNTIME_INCLUDE_DIR was not installed.
# Needs no network; GENERATOR, MAKE_PROGRAM, CXX_COMPILER, CXX_FLAGS (the
# sanitizers, if any) and BUILD_TYPE are those of the build tree, and so are
# TOOLCHAIN_FILE and EMULATOR (its words joined by "|") in a cross build.
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER MODEL RUNTIME_INCLUDE_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_consumer.cmake needs -D${var}=...")
  endif()
endforeach()

set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(
  COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --component runtime
  COMMAND_ERROR_IS_FATAL ANY)
# Every public header, also those the consumer does not include.
file(GLOB_RECURSE headers RELATIVE ${RUNTIME_INCLUDE_DIR} ${RUNTIME_INCLUDE_DIR}/ariadne/*.h)
foreach(header IN LISTS headers)
  if(NOT EXISTS ${prefix}/include/${header})
    message(FATAL_ERROR "${header} is not installed: add it to FILE_SET HEADERS in runtime/CMakeLists.txt")
  endif()
endforeach()
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
          -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
          -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_PREFIX_PATH=${prefix}
          "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${CXX_FLAGS}"
          "-DCMAKE_TOOLCHAIN_FILE=${TOOLCHAIN_FILE}"
  COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build COMMAND_ERROR_IS_FATAL ANY)
string(REPLACE "|" ";" emulator "${EMULATOR}")
execute_process(COMMAND ${emulator} ${WORK_DIR}/build/ariadne_consumer ${MODEL}
                COMMAND_ERROR_IS_FATAL ANY)
