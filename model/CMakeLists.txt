# rigtwin::model — rig and powder physics that is not DEM (Eq. 1-8, 15-17). Depends on nothing
# of ours; everything else depends on it.
file(GLOB MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rigtwin_add_library(model SOURCES ${MODEL_SOURCES} PUBLIC_DEPS Eigen3::Eigen)
