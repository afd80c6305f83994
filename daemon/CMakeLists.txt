add_subdirectory(io)

file(GLOB DAEMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM DAEMON_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(toonface_daemon STATIC ${DAEMON_SOURCES})
target_link_libraries(toonface_daemon
  PUBLIC toonface_common toonface_io toonface_tracker toonface_avatar toonface_portrait
         toonface_portrait_train toonface_vdfes_build opencv_core
         opencv_imgproc opencv_imgcodecs spdlog::spdlog tomlplusplus::tomlplusplus
         nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads
  PRIVATE PkgConfig::SYSTEMD glfw)
# Where default_models_dir() looks (daemon/config.hpp). The installed models
# are found from the executable, so only the path from bin/ to them is
# compiled in; the absolute one is the fallback when /proc is not readable.
include(GNUInstallDirs)
file(RELATIVE_PATH TOONFACE_MODELS_FROM_BINDIR "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/toonface/models")
set(TOONFACE_CONFIG_DEFINITIONS
  TOONFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TOONFACE_BUILD_DIR="${PROJECT_BINARY_DIR}"
  TOONFACE_MODELS_FROM_BINDIR="${TOONFACE_MODELS_FROM_BINDIR}"
  TOONFACE_INSTALLED_MODELS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/toonface/models")
set_property(SOURCE config.cpp APPEND PROPERTY COMPILE_DEFINITIONS ${TOONFACE_CONFIG_DEFINITIONS})
# tests/ builds config.cpp on its own too (test_config).
set(TOONFACE_CONFIG_DEFINITIONS ${TOONFACE_CONFIG_DEFINITIONS} PARENT_SCOPE)

# `run`'s config when --config is not given: where `cmake --install` puts it
# for the configured prefix.
include(${PROJECT_SOURCE_DIR}/cmake/config-dir.cmake)
toonface_config_dir(TOONFACE_CONFIG_DIR "${CMAKE_INSTALL_PREFIX}" "${CMAKE_INSTALL_SYSCONFDIR}")
set_property(SOURCE main.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  TOONFACE_DEFAULT_CONFIG="${TOONFACE_CONFIG_DIR}/toonface.toml")
add_executable(toonface main.cpp)
target_link_libraries(toonface PRIVATE toonface_daemon)
