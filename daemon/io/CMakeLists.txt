# The daemon's inputs and outputs: frame pool, sources (file, V4L2) and
# sinks (file, RTP, v4l2loopback).
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(toonface_io STATIC ${IO_SOURCES})
target_link_libraries(toonface_io
  PUBLIC toonface_common Threads::Threads
  PRIVATE PkgConfig::LIBAV)
