find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

add_library(ariadne_tools_common
  common/episode_options.cc
  common/render.cc
  common/trace_json.cc
)
add_library(ariadne::tools_common ALIAS ariadne_tools_common)
target_include_directories(ariadne_tools_common PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(ariadne_tools_common SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(ariadne_tools_common
  PUBLIC ariadne::cli ariadne::sim ariadne::runtime ariadne::baselines ariadne::model_io
         nlohmann_json::nlohmann_json CLI11::CLI11 ${OpenCV_LIBS})
target_compile_options(ariadne_tools_common PRIVATE -Wall -Wextra)
target_compile_definitions(ariadne_tools_common
  PRIVATE ARIADNE_SHIPPED_MODEL="${PROJECT_SOURCE_DIR}/models/default.ariadne")

add_executable(ariadne-eval eval/main.cc)
target_link_libraries(ariadne-eval PRIVATE ariadne::tools_common)
target_compile_options(ariadne-eval PRIVATE -Wall -Wextra)

add_executable(ariadne-explore explore/main.cc)
target_link_libraries(ariadne-explore PRIVATE ariadne::tools_common)
target_compile_options(ariadne-explore PRIVATE -Wall -Wextra)

add_executable(ariadne-mapgen mapgen/main.cc)
target_link_libraries(ariadne-mapgen PRIVATE ariadne::tools_common)
target_compile_options(ariadne-mapgen PRIVATE -Wall -Wextra)

add_executable(ariadne-model model/main.cc)
target_link_libraries(ariadne-model PRIVATE ariadne::tools_common)
target_compile_definitions(ariadne-model PRIVATE ARIADNE_VERSION="${PROJECT_VERSION}")
target_compile_options(ariadne-model PRIVATE -Wall -Wextra)
