# The VDFES builder (docs/vdfes.md): sketches in, a model file out. Only the
# daemon's vdfes commands link it; the runtime (avatar/) does not, so pugixml
# and OpenMesh stay out of the renderer.
add_library(toonface_vdfes_build STATIC base_model.cpp character.cpp closed_surface.cpp
            extrude.cpp feature_curves.cpp key_deformation.cpp mesh.cpp model_build.cpp patch.cpp
            sketch.cpp
            svg.cpp truth.cpp)
target_link_libraries(toonface_vdfes_build PUBLIC toonface_common toonface_avatar Eigen3::Eigen PRIVATE
                      pugixml::pugixml nlohmann_json::nlohmann_json opencv_core opencv_imgproc
                      OpenMeshCore OpenMeshTools)
