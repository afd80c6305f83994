find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per folder of unit tests: tests/<name>/*.cpp -> test_<name>.
# toonface_test_folder(name [SERIAL] libraries...)
function(toonface_test_folder name)
  set(serial FALSE)
  set(libraries ${ARGN})
  if(libraries AND "${ARGV1}" STREQUAL "SERIAL")
    set(serial TRUE)
    list(REMOVE_AT libraries 0)
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${name} ${sources})
  target_link_libraries(test_${name} PRIVATE ${libraries} GTest::gtest GTest::gtest_main)
  target_include_directories(test_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  # Test code at -O0: its speed is not what is measured (the libraries keep
  # their own -O2/-O3), and gtest's templates compile in half of -O2's time
  # (preview_test.cpp: 16.2 s at -O2, 11.2 s at -O1, 8.3 s at -O0, 2-core
  # machine). The sanitizer builds keep -O1, as their docs advise.
  if(TOONFACE_SANITIZE)
    set(test_opt -O1)
  else()
    set(test_opt -O0)
  endif()
  target_compile_options(test_${name} PRIVATE $<$<CONFIG:RelWithDebInfo,Release>:${test_opt}>)
  target_compile_definitions(test_${name} PRIVATE
    TOONFACE_DEFAULT_DATA_DIR="${TOONFACE_DEFAULT_DATA_DIR}"
    TOONFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TOONFACE_BINARY_DIR="${PROJECT_BINARY_DIR}"
    TOONFACE_EXE="$<TARGET_FILE:toonface>")
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "TOONFACE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" RUN_SERIAL ${serial})
endfunction()

add_test(NAME Layering.StagesDoNotIncludeEachOther
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-layering.sh)

toonface_test_folder(common toonface_common)
toonface_test_folder(io toonface_io)
toonface_test_folder(tracker toonface_tracker opencv_imgcodecs opencv_videoio dlib::dlib)
toonface_test_folder(avatar toonface_avatar opencv_imgcodecs)
toonface_test_folder(vdfes toonface_vdfes_build)
toonface_test_folder(portrait toonface_portrait toonface_avatar toonface_tracker)
toonface_test_folder(daemon toonface_daemon)
# The fuzz targets' saved crash inputs and seeds (fuzz/), replayed.
toonface_test_folder(fuzz toonface_fuzz_targets)
if(TOONFACE_FUZZ)
  # fuzz/run.sh's build: the targets are instrumented for the fuzzer.
  target_compile_options(test_fuzz PRIVATE -fsanitize=address,undefined)
  target_link_options(test_fuzz PRIVATE -fsanitize=address,undefined,fuzzer-no-link)
endif()
add_dependencies(test_daemon toonface)  # the --preview tests run the binary
add_dependencies(test_vdfes toonface)  # command_test.cpp runs the binary

# The pipeline's threads with fake stages, built from its own sources so the
# sanitizer builds (TSan, ASan/UBSan) need not compile dlib or the renderer:
# the capture, track and render threads and the live output thread
# (output_rate_test.cpp).
toonface_test_folder(pipeline toonface_io opencv_imgproc spdlog::spdlog)
if(TARGET test_pipeline)
  target_sources(test_pipeline PRIVATE
    ${PROJECT_SOURCE_DIR}/daemon/pipeline.cpp ${PROJECT_SOURCE_DIR}/avatar/mapper.cpp)
endif()
# The config loader and its TOML guard built from their own sources, so the
# sanitizer builds need not compile the rest of the daemon (CI runs its
# crash inputs under ASan in the fuzzing step instead: scripts/test.sh).
toonface_test_folder(config toonface_io tomlplusplus::tomlplusplus opencv_core opencv_imgproc)
if(TARGET test_config)
  target_sources(test_config PRIVATE
    ${PROJECT_SOURCE_DIR}/daemon/config.cpp ${PROJECT_SOURCE_DIR}/daemon/toml_guard.cpp
    ${PROJECT_SOURCE_DIR}/portrait/colours.cpp)
  target_compile_definitions(test_config PRIVATE ${TOONFACE_CONFIG_DEFINITIONS})
endif()
toonface_test_folder(integration nlohmann_json::nlohmann_json)
add_dependencies(test_integration toonface)
# install_test.cpp runs `cmake --install` of this build into temp folders.
target_compile_definitions(test_integration PRIVATE TOONFACE_CMAKE_COMMAND="${CMAKE_COMMAND}")
toonface_test_folder(realtime SERIAL nlohmann_json::nlohmann_json)
add_dependencies(test_realtime toonface)

# Real V4L2 devices under qemu (vivid, v4l2loopback): see tests/v4l2/.
add_subdirectory(v4l2)
