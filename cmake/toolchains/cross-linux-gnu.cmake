# Shared by the Debian cross toolchains in this folder; each sets
# ARIADNE_CROSS_TRIPLE and CMAKE_SYSTEM_PROCESSOR, then includes this file.
# Needs Debian's g++-<triple> (and qemu-user to run the tests):
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
#         -DARIADNE_RUNTIME_ONLY=ON
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${ARIADNE_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${ARIADNE_CROSS_TRIPLE}-g++)

# Libraries and headers of the target come from the cross sysroot; programs
# (flatc) from the build machine.
set(CMAKE_FIND_ROOT_PATH /usr/${ARIADNE_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
# Package configs from both: the header-only ones the runtime needs
# (flatbuffers, nlohmann_json) are the build machine's.
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
# flatbuffers keeps its config under the build machine's multiarch folder.
execute_process(COMMAND gcc -print-multiarch OUTPUT_VARIABLE ARIADNE_HOST_MULTIARCH
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(ARIADNE_HOST_MULTIARCH AND NOT FlatBuffers_DIR)
  set(FlatBuffers_DIR /usr/lib/${ARIADNE_HOST_MULTIARCH}/cmake/flatbuffers)
endif()
# Those header-only packages live in the build machine's /usr/include, which
# must come after the sysroot's C and C++ headers, never before them
# (#include_next in libstdc++): searched last with -idirafter, and not
# repeated by CMake as -isystem.
set(CMAKE_C_FLAGS_INIT "-idirafter /usr/include")
set(CMAKE_CXX_FLAGS_INIT "-idirafter /usr/include")
list(APPEND CMAKE_C_IMPLICIT_INCLUDE_DIRECTORIES /usr/include)
list(APPEND CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES /usr/include)

# The test programs run under qemu-user, with the sysroot's loader and libraries.
find_program(ARIADNE_QEMU qemu-${ARIADNE_QEMU_ARCH})
if(ARIADNE_QEMU)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${ARIADNE_QEMU} -L /usr/${ARIADNE_CROSS_TRIPLE})
endif()
