add_library(toonface_common STATIC check.cpp one_euro.cpp pinned_runs.cpp)
target_include_directories(toonface_common PUBLIC ${PROJECT_SOURCE_DIR})
