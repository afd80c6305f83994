# The premium rig's runtime (avatar/vdfes/: the model reader, the poser) is
# part of the avatar library; its builder (vdfes/build/) is not.
file(GLOB AVATAR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/vdfes/*.cpp)
add_library(toonface_avatar STATIC ${AVATAR_SOURCES})
# libOSMesa exports the GL entry points itself, so no separate libGL.
target_link_libraries(toonface_avatar PUBLIC toonface_common PRIVATE PkgConfig::OSMESA Eigen3::Eigen
                      spdlog::spdlog nlohmann_json::nlohmann_json)
target_compile_definitions(toonface_avatar PRIVATE
  TOONFACE_RIGS_DIR="${PROJECT_SOURCE_DIR}/models/rigs")
add_subdirectory(vdfes/build)
