# The parsers of outside input behind one call each (targets.cpp), for
#   - the libFuzzer harnesses fuzz_NAME (-DTOONFACE_FUZZ=ON, clang only;
#     fuzz/run.sh builds them in build-fuzz and runs each for a bounded time);
#   - tests/fuzz/, which replays the saved crash inputs and the seeds through
#     the same calls in the normal and the sanitizer builds.
# The target names come from targets.cpp's table, so a new target there gets
# its harness without an edit here.
file(STRINGS targets.cpp target_lines REGEX "^ *Target\\{\"[a-z0-9_]+\"")
set(TOONFACE_FUZZ_TARGETS "")
foreach(line IN LISTS target_lines)
  string(REGEX REPLACE "^ *Target\\{\"([a-z0-9_]+)\".*" "\\1" name "${line}")
  list(APPEND TOONFACE_FUZZ_TARGETS ${name})
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS targets.cpp)

# What the targets call, compiled on its own for the fuzzer and sanitizer
# builds: those must not build dlib's detector, the renderer or FFmpeg's
# sinks, which no parser needs (a fuzz build of everything took minutes
# more). Unused functions of these files (the detector a StillDetector
# calls, the sinks open_sink() opens) are dropped at link time.
set(parser_sources
  daemon/config.cpp daemon/toml_guard.cpp daemon/io/output_url.cpp
  avatar/rig.cpp avatar/scene.cpp avatar/geometry.cpp
  tracker/pose_model.cpp tracker/shape_model.cpp tracker/pnp_pose.cpp tracker/still_detector.cpp
  tracker/svm_model.cpp tracker/libsvm_text.cpp tracker/svm_model_file.cpp tracker/smile_model.cpp
  tracker/emotion_model.cpp tracker/expression_features.cpp tracker/landmark_fitter.cpp
  tracker/model_cache.cpp
  portrait/colours.cpp portrait/compose.cpp portrait/descriptors.cpp portrait/drawing.cpp
  portrait/face_stats.cpp portrait/image_features.cpp
  portrait/match.cpp portrait/organ_library.cpp portrait/portrait.cpp
  avatar/vdfes/build/character.cpp avatar/vdfes/build/sketch.cpp avatar/vdfes/build/svg.cpp
  avatar/vdfes/model.cpp avatar/vdfes/poser.cpp)
list(TRANSFORM parser_sources PREPEND ${PROJECT_SOURCE_DIR}/)

if(TOONFACE_FUZZ OR TOONFACE_SANITIZE)
  add_library(toonface_fuzz_parsers STATIC ${parser_sources})
  target_link_libraries(toonface_fuzz_parsers
    PUBLIC toonface_common opencv_core opencv_imgproc opencv_objdetect opencv_calib3d dlib::dlib
           Eigen3::Eigen nlohmann_json::nlohmann_json pugixml::pugixml ${SVM_LIBRARY})
  target_include_directories(toonface_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR} ${SVM_INCLUDE_DIR})
  target_compile_options(toonface_fuzz_parsers PUBLIC -ffunction-sections -fdata-sections)
  target_link_options(toonface_fuzz_parsers INTERFACE -Wl,--gc-sections)
  if(TOONFACE_FUZZ)
    # GNU ld keeps the sections the coverage tables point to; lld drops them.
    target_link_options(toonface_fuzz_parsers INTERFACE -fuse-ld=lld)
  endif()
  # As daemon/CMakeLists.txt gives config.cpp (default_models_dir()): a
  # harness in this build tree reads the checkout's models/.
  include(GNUInstallDirs)
  target_compile_definitions(toonface_fuzz_parsers PRIVATE
    TOONFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TOONFACE_BUILD_DIR="${PROJECT_BINARY_DIR}"
    TOONFACE_MODELS_FROM_BINDIR="../share/toonface/models"
    TOONFACE_INSTALLED_MODELS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/toonface/models"
    TOONFACE_RIGS_DIR="${PROJECT_SOURCE_DIR}/models/rigs")
  if(TOONFACE_FUZZ)
    # toml++ from its headers, so that the fuzzer sees (and instruments) its
    # parser rather than Debian's shared library.
    target_compile_definitions(toonface_fuzz_parsers PUBLIC TOML_HEADER_ONLY=1)
  else()
    target_link_libraries(toonface_fuzz_parsers PUBLIC tomlplusplus::tomlplusplus)
  endif()
else()
  # The normal build has every library already: the replay runs the very
  # objects the daemon is made of.
  add_library(toonface_fuzz_parsers INTERFACE)
  target_link_libraries(toonface_fuzz_parsers INTERFACE toonface_daemon)
endif()

add_library(toonface_fuzz_targets STATIC targets.cpp)
target_link_libraries(toonface_fuzz_targets PUBLIC toonface_fuzz_parsers)
target_include_directories(toonface_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(toonface_fuzz_targets PRIVATE TOONFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(TOONFACE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TOONFACE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(TOONFACE_SANITIZE)
    message(FATAL_ERROR "TOONFACE_FUZZ brings its own sanitizers: leave TOONFACE_SANITIZE empty")
  endif()
  # Coverage for the fuzzer, ASan and UBSan (every finding stops the input),
  # and the libraries' own assertions (nlohmann's JSON_ASSERT, toml++'s
  # TOML_ASSERT): what they catch is undefined behaviour in a release build.
  set(fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
                 -O1 -UNDEBUG)
  foreach(lib toonface_fuzz_parsers toonface_fuzz_targets)
    target_compile_options(${lib} PRIVATE ${fuzz_flags} -fsanitize=fuzzer-no-link)
  endforeach()
  add_custom_target(toonface_fuzzers)
  foreach(name IN LISTS TOONFACE_FUZZ_TARGETS)
    add_executable(fuzz_${name} harness.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE TOONFACE_FUZZ_TARGET="${name}")
    target_compile_options(fuzz_${name} PRIVATE ${fuzz_flags} -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_${name} PRIVATE toonface_fuzz_targets)
    add_dependencies(toonface_fuzzers fuzz_${name})
  endforeach()
endif()
