# Real V4L2 devices: a qemu guest running Debian's kernel with vivid and
# v4l2loopback (see run-qemu.sh). The executables here run inside the guest,
# so they are not discovered as host tests; the one ctest entry boots the guest.
add_executable(v4l2_guest_tests capture_test.cpp)
target_link_libraries(v4l2_guest_tests PRIVATE toonface_io GTest::gtest GTest::gtest_main)
target_include_directories(v4l2_guest_tests PRIVATE ${PROJECT_SOURCE_DIR})

add_executable(v4l2_frame_check frame_check.cpp)
target_link_libraries(v4l2_frame_check PRIVATE opencv_core opencv_imgproc opencv_imgcodecs
                      CLI11::CLI11)

# Under emulation every toonface start costs ~45 s and every consumer ~30 s,
# so CI's 5-minute budget holds the capture tests and the virtual camera at
# YUYV 640x480 on the exclusive_caps=1 device (ffmpeg and v4l2-ctl). The whole
# matrix and the consumers/loss/compliance groups:
#   TF_V4L2_TIMEOUT_S=900 tests/v4l2/run-qemu.sh BUILD_DIR all
add_test(NAME V4l2.QemuGuest
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-qemu.sh ${PROJECT_BINARY_DIR} capture vcam)
# run-qemu.sh kills a hung guest after 270 s and reports; this is the backstop.
# Labelled "qemu": scripts/test.sh runs it only with TOONFACE_V4L2_TESTS=1
# until it is stable (the first ffmpeg read of an exclusive_caps=1 device can
# race toonface's first write under emulation; see the closing note).
set_tests_properties(V4l2.QemuGuest PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS qemu
  ENVIRONMENT "TF_VCAM_FORMATS=yuyv;TF_VCAM_SIZES=640x480;TF_VCAM_DEVICES=exclusive")
