add_library(toonface_common STATIC check.cpp file_read.cpp file_write.cpp json_file.cpp stats.cpp
            one_euro.cpp pinned_runs.cpp)
target_include_directories(toonface_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(toonface_common PUBLIC nlohmann_json::nlohmann_json)
