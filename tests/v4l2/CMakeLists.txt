# Real V4L2 devices: a qemu guest running Debian's kernel with vivid and
# v4l2loopback (see run-qemu.sh). The executables here run inside the guest,
# so they are not discovered as host tests; the one ctest entry boots the guest.
add_executable(v4l2_guest_tests capture_test.cpp)
target_link_libraries(v4l2_guest_tests PRIVATE toonface_io GTest::gtest GTest::gtest_main)
target_include_directories(v4l2_guest_tests PRIVATE ${PROJECT_SOURCE_DIR})

add_executable(v4l2_stall_probe stall_probe.cpp)

add_executable(v4l2_frame_check frame_check.cpp)
target_link_libraries(v4l2_frame_check PRIVATE opencv_core opencv_imgproc opencv_imgcodecs
                      CLI11::CLI11)

# CI's subset: every point of the issue once, at its smallest size. Under
# emulation toonface's first start costs 17-32 s (half of it loading the
# tracker's model) and later ones 6-10 s, so it has four starts: capture
# (YUYV 640x480, MJPEG where offered), the virtual camera in I420 640x480 on
# both loopback devices (ffmpeg and v4l2-ctl) with the compliance checks on
# that same run (TF_VCAM_COMPLIANCE), consumers and camera loss in YUYV,
# and the whole path (face). The whole matrix:
#   TF_V4L2_TIMEOUT_S=900 tests/v4l2/run-qemu.sh BUILD_DIR all
add_test(NAME V4l2.QemuGuest
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-qemu.sh ${PROJECT_BINARY_DIR}
                 capture vcam consumers loss face)
# run-qemu.sh kills a hung guest after TF_V4L2_TIMEOUT_S and reports; the
# ctest timeout is the backstop.
# Labelled "qemu": scripts/test.sh runs it only with TOONFACE_V4L2_TESTS=1.
set_tests_properties(V4l2.QemuGuest PROPERTIES TIMEOUT 330 RUN_SERIAL TRUE LABELS qemu
  ENVIRONMENT "TF_V4L2_TIMEOUT_S=300;TF_CAPTURE_FILTER=Sizes/VividCapture.*/640x480:VividCaptureMjpeg.*;TF_VCAM_FORMATS=i420;TF_VCAM_SIZES=640x480;TF_VCAM_COMPLIANCE=1")
