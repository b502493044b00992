# ccx_ref: CalculiX (ccx) as a third, independent reference (issue 15). Links model/ only.
file(GLOB ccx_ref_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(ccx_ref STATIC ${ccx_ref_sources})
target_include_directories(ccx_ref PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ccx_ref PUBLIC model)
