# Reading and writing weights and model files: the model writer, the published
# initialisation, weight manifests and PyTorch checkpoints. Shared by the tools
# and the trainer; no OpenCV. The .pth importer (zlib) is left out of builds
# without the tools (ARIADNE_RUNTIME_ONLY), whose tests need only the writer.
find_package(nlohmann_json 3 REQUIRED)

add_library(ariadne_model_io model_writer.cc)
add_library(ariadne::model_io ALIAS ariadne_model_io)
target_include_directories(ariadne_model_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ariadne_model_io
  PUBLIC ariadne::runtime
  PRIVATE ariadne::schema nlohmann_json::nlohmann_json)
target_compile_options(ariadne_model_io PRIVATE -Wall -Wextra)
if(ARIADNE_BUILD_TOOLS)
  find_package(ZLIB REQUIRED)
  target_sources(ariadne_model_io PRIVATE pth_reader.cc)
  target_link_libraries(ariadne_model_io PRIVATE ZLIB::ZLIB)
endif()
