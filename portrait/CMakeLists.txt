# The personalized portrait (paper 001, section III.A): organ descriptors,
# the organ library, the organ-match model, composition into a rig.
add_library(toonface_portrait STATIC colours.cpp compose.cpp descriptors.cpp drawing.cpp face_stats.cpp
            frame_picker.cpp image_features.cpp match.cpp
            organ_library.cpp portrait.cpp)
target_link_libraries(toonface_portrait PUBLIC toonface_common opencv_core opencv_imgproc
                      nlohmann_json::nlohmann_json)

# Tooling: measuring the match model's normalisation on real faces.
add_library(toonface_portrait_train STATIC train/measure_stats.cpp)
target_link_libraries(toonface_portrait_train PUBLIC toonface_portrait)
