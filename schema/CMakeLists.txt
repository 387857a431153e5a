# The model file schema. flatc generates the C++ accessors at build time into
# ${CMAKE_BINARY_DIR}/generated/ariadne/schema/model_generated.h, included as
# "ariadne/schema/model_generated.h". Besides the read-only accessors the header
# has the mutable accessors (--gen-mutable) and the object API (--gen-object-api)
# that the tools and tests use to write and edit files; the runtime uses only
# the accessors and the Verifier, which are header-only and need neither
# exceptions nor RTTI.
find_program(FLATC flatc REQUIRED)
# GLOBAL: ariadne::schema names flatbuffers::flatbuffers in every folder that links it.
find_package(FlatBuffers CONFIG REQUIRED GLOBAL)
# For the installed package, which must find this release again (runtime/).
set(ARIADNE_FLATBUFFERS_VERSION ${FlatBuffers_VERSION} PARENT_SCOPE)

set(ARIADNE_SCHEMA_OUT_DIR ${CMAKE_BINARY_DIR}/generated/ariadne/schema)
set(ARIADNE_SCHEMA_HEADER ${ARIADNE_SCHEMA_OUT_DIR}/model_generated.h)
add_custom_command(
  OUTPUT ${ARIADNE_SCHEMA_HEADER}
  COMMAND ${FLATC} --cpp --scoped-enums --gen-mutable --gen-object-api
          -o ${ARIADNE_SCHEMA_OUT_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/model.fbs
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model.fbs
  COMMENT "flatc: generating model_generated.h from model.fbs"
  VERBATIM)
add_custom_target(ariadne_schema_generate DEPENDS ${ARIADNE_SCHEMA_HEADER})

# Header-only: the generated header and the flatbuffers headers. Linking it
# makes the target wait for the generation.
add_library(ariadne_schema INTERFACE)
add_library(ariadne::schema ALIAS ariadne_schema)
add_dependencies(ariadne_schema ariadne_schema_generate)
target_sources(ariadne_schema INTERFACE FILE_SET HEADERS BASE_DIRS ${CMAKE_BINARY_DIR}/generated
               FILES ${ARIADNE_SCHEMA_HEADER})
# config_fields.h is for the model writer and loader built here, not installed.
target_include_directories(ariadne_schema INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
# Only flatbuffers' headers, not its library; in the installed package the
# target comes from find_dependency(FlatBuffers) in ariadneConfig.cmake.
target_include_directories(ariadne_schema SYSTEM INTERFACE
  $<TARGET_PROPERTY:flatbuffers::flatbuffers,INTERFACE_INCLUDE_DIRECTORIES>)
# The verifier then records how far into the buffer the file reaches, so that
# Model::Load() can refuse bytes after its end. It changes the inline
# Verifier's code, so every target that includes the schema must agree on it
# (one definition rule): it is set here, for all of them and the installed package.
target_compile_definitions(ariadne_schema INTERFACE FLATBUFFERS_TRACK_VERIFIER_BUFFER_SIZE)
set_target_properties(ariadne_schema PROPERTIES EXPORT_NAME schema)
install(TARGETS ariadne_schema EXPORT ariadneTargets FILE_SET HEADERS COMPONENT runtime)
