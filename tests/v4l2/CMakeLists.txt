# Real V4L2 devices: a qemu guest running Debian's kernel with vivid and
# v4l2loopback (see run-qemu.sh). The executables here run inside the guest,
# so they are not discovered as host tests; the one ctest entry boots the guest.
add_executable(v4l2_guest_tests capture_test.cpp)
target_link_libraries(v4l2_guest_tests PRIVATE toonface_io GTest::gtest GTest::gtest_main)
target_include_directories(v4l2_guest_tests PRIVATE ${PROJECT_SOURCE_DIR})

add_executable(v4l2_stall_probe stall_probe.cpp)

add_executable(v4l2_frame_check frame_check.cpp)
target_link_libraries(v4l2_frame_check PRIVATE opencv_core opencv_imgproc
                      CLI11::CLI11)

# CI's subset: every point of the issue once. Under emulation a toonface
# start costs 6-11 s with the model caches run-qemu.sh makes natively, so it
# has four starts: capture (YUYV at 640x480 and 1280x720, MJPEG where
# offered), the virtual camera in I420 640x480 on both loopback devices
# (ffmpeg and v4l2-ctl) with the compliance checks on that same run
# (TF_VCAM_COMPLIANCE), consumers and camera loss in YUYV, and the whole
# path (face). 3m45s on a 2-core machine with the kernel already prepared.
# Plus the MJPEG webcam (mjpeg: ffmpeg writing MJPEG into v4l2loopback) at
# 1280x720 only, read for 5 s: format, content and order checked, the rate
# reported (under TCG toonface captures 1280x720 MJPEG at 6-12 fps and
# 1920x1080 at 2-4, so the rate is not judged); it adds 12-27 s to the
# guest (4-11 s of it ffmpeg's first start, which the vcam group paid
# before) and under 1 s on the host. Last, the service: systemd booted as
# PID 1, the installed unit started with its whole sandbox (guest.sh
# test_service); 12-20 s to boot systemd, 26-29 s to start toonface, about
# 3.7 min in all for the group on a host at load 7-9 (2-core, shared).
# A busy host makes it slow, never failing: on one shared with other jobs
# (load 8-9) the whole subset took 22m28s (the guest 1256 s) and passed; the
# guest is killed as hung only when its console stays silent for 120 s (it
# beats every 20 s), and after 40 min in all (TF_V4L2_TIMEOUT_S); the ctest
# timeout is above that.
# The whole matrix (YUYV and I420 at both sizes, MJPEG at 1280x720 and
# 1920x1080, toonface run on the MJPEG camera; 7m17s before MJPEG, which
# adds about 2 min under TCG, on a quiet host):
#   tests/v4l2/run-qemu.sh BUILD_DIR all
# The rates the groups report but do not judge, measured (idle host):
#   tests/v4l2/run-qemu.sh BUILD_DIR speed
add_test(NAME V4l2.QemuGuest
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-qemu.sh ${PROJECT_BINARY_DIR}
                 capture mjpeg vcam consumers loss face service)
# run-qemu.sh kills a hung guest (silent for TF_V4L2_SILENCE_S) and reports;
# the ctest timeout is the backstop (it also covers fetching the kernel and
# building v4l2loopback on a fresh machine).
# Labelled "qemu": scripts/test.sh runs it after the other tests (TOONFACE_V4L2_TESTS=0
# skips it).
set_tests_properties(V4l2.QemuGuest PROPERTIES TIMEOUT 2700 RUN_SERIAL TRUE LABELS qemu
  ENVIRONMENT "TF_CAPTURE_FILTER=Sizes/VividCapture.*:VividCaptureMjpeg.*;TF_MJPEG_SIZES=1280x720;TF_MJPEG_SECONDS=5;TF_VCAM_FORMATS=i420;TF_VCAM_SIZES=640x480;TF_VCAM_COMPLIANCE=1;TF_VCAM_SHARED_READERS=v4l2-ctl")
