cmake_minimum_required(VERSION 3.25)
project(toonface VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# "address,undefined" or "thread"; empty for none.
set(TOONFACE_SANITIZE "" CACHE STRING "Sanitizers to build with")
option(TOONFACE_BUILD_TESTS "Build the tests" ON)
# Warnings are errors for CI and developers (scripts/test.sh turns it on), not
# for users: a newer compiler's new warning must not stop their build.
option(TOONFACE_WERROR "Treat warnings as errors" OFF)
# The libFuzzer harnesses of fuzz/ (clang only; fuzz/run.sh builds them).
option(TOONFACE_FUZZ "Build the fuzz harnesses (fuzz/)" OFF)

add_compile_options(-Wall -Wextra)
if(TOONFACE_WERROR)
  add_compile_options(-Werror)
endif()
# RelWithDebInfo's debug information. "lines" (-g1: functions and line
# tables) is what stack traces, sanitizer reports and perf need, and compiles
# the dlib, Eigen and gtest code in two thirds of full -g's time (63 s against
# 91 s for the six heaviest files, this 2-core machine). "full" is plain -g,
# for stepping through locals in a debugger.
set(TOONFACE_DEBUG_INFO "lines" CACHE STRING "RelWithDebInfo debug information: lines or full")
set_property(CACHE TOONFACE_DEBUG_INFO PROPERTY STRINGS lines full)
if(TOONFACE_DEBUG_INFO STREQUAL "lines")
  add_compile_options($<$<CONFIG:RelWithDebInfo>:-g1>)
elseif(NOT TOONFACE_DEBUG_INFO STREQUAL "full")
  message(FATAL_ERROR "TOONFACE_DEBUG_INFO is '${TOONFACE_DEBUG_INFO}': lines or full")
endif()
if(TOONFACE_SANITIZE)
  # -O1, as the sanitizers' own docs advise: their reports keep every frame,
  # and the build takes half the time of -O2 (json_file.cpp under ASan+UBSan:
  # 24 s against 53 s, 2-core machine).
  add_compile_options(-fsanitize=${TOONFACE_SANITIZE} -fno-omit-frame-pointer -O1)
  add_link_options(-fsanitize=${TOONFACE_SANITIZE})
endif()

find_package(PkgConfig REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d objdetect)
find_package(dlib REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(glfw3 REQUIRED)
find_package(pugixml REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_library(SVM_LIBRARY svm REQUIRED)
find_path(SVM_INCLUDE_DIR libsvm/svm.h REQUIRED)

# Where tests find ../shared/data unless TOONFACE_DATA says otherwise.
set(TOONFACE_DEFAULT_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data")

add_subdirectory(common)
add_subdirectory(tracker)
add_subdirectory(avatar)
add_subdirectory(portrait)
add_subdirectory(daemon)
add_subdirectory(fuzz)
if(TOONFACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(bench)
endif()

include(GNUInstallDirs)
install(TARGETS toonface RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/toonface/models
        FILES_MATCHING PATTERN "*.json" PATTERN "*.model" PATTERN "*.md")
# The config (kept when edited) and the unit, with the install-time prefix's
# paths: cmake/install-config-and-unit.cmake.
install(CODE "set(TOONFACE_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
  set(CMAKE_INSTALL_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  set(CMAKE_INSTALL_SYSCONFDIR \"${CMAKE_INSTALL_SYSCONFDIR}\")
  set(CMAKE_INSTALL_DOCDIR \"${CMAKE_INSTALL_DOCDIR}\")")
install(SCRIPT cmake/install-config-and-unit.cmake)
# The README and what it refers to, at the same relative paths.
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs FILES_MATCHING PATTERN "*.md")
install(FILES models/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/models)
