add_subdirectory(io)

file(GLOB DAEMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM DAEMON_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(toonface_daemon STATIC ${DAEMON_SOURCES})
target_link_libraries(toonface_daemon
  PUBLIC toonface_common toonface_io toonface_tracker toonface_avatar opencv_core
         opencv_imgproc opencv_imgcodecs spdlog::spdlog tomlplusplus::tomlplusplus
         nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads
  PRIVATE PkgConfig::SYSTEMD glfw)
include(GNUInstallDirs)
target_compile_definitions(toonface_daemon PUBLIC
  TOONFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TOONFACE_INSTALLED_MODELS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/toonface/models")

add_executable(toonface main.cpp)
target_link_libraries(toonface PRIVATE toonface_daemon)
