# A downstream project using the installed ariadne package, as a robot's
# firmware build would: configured by the consumer_package test
# (tests/CMakeLists.txt) with -DCMAKE_PREFIX_PATH=<install prefix>.
cmake_minimum_required(VERSION 3.25)
project(ariadne_consumer LANGUAGES CXX)

find_package(ariadne 0.1 REQUIRED)
message(STATUS "ariadne ${ariadne_VERSION} from ${ariadne_DIR}")

add_executable(ariadne_consumer main.cc)
target_link_libraries(ariadne_consumer PRIVATE ariadne::runtime ariadne::baselines)
