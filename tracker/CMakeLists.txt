file(GLOB TRACKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(toonface_tracker STATIC ${TRACKER_SOURCES})
target_link_libraries(toonface_tracker
  PUBLIC toonface_common opencv_core opencv_imgproc
  PRIVATE dlib::dlib opencv_imgcodecs opencv_calib3d opencv_objdetect opencv_video Eigen3::Eigen
          nlohmann_json::nlohmann_json ${SVM_LIBRARY})
target_include_directories(toonface_tracker PRIVATE ${SVM_INCLUDE_DIR})
# dlib's HOG detector and shape predictor run 4-7x slower below -O3.
target_compile_options(toonface_tracker PRIVATE -O3)
