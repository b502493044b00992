# One GoogleTest executable per library, built from every tests/{unit,verification,regression}/<lib>_*.cpp.
include(GoogleTest)


function(memdem_test_suite name)
  file(GLOB sources CONFIGURE_DEPENDS
    ${CMAKE_CURRENT_SOURCE_DIR}/unit/${name}_*.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/verification/${name}_*.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/regression/${name}_*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${name} ${sources})
  target_link_libraries(test_${name} ${ARGN} GTest::gtest GTest::gtest_main)
  target_include_directories(test_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${name} PRIVATE
    MEMDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MEMDEM_SHARED_DIR="${MEMDEM_SHARED_DIR}"
    MEMDEM_EXE="$<TARGET_FILE:memdem>")
  if(name STREQUAL "cli")  # only the command-line suite runs the program
    add_dependencies(test_${name} memdem)
  endif()
  gtest_discover_tests(test_${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 900)
endfunction()

memdem_test_suite(model model ${VTK_LIBRARIES})
memdem_test_suite(dem dem)
memdem_test_suite(fem fem_ref)
memdem_test_suite(ccx ccx_ref)
memdem_test_suite(cli compare)
add_subdirectory(redteam)  # RedTeam.Quick (label redteam): issue 13, tests/redteam/README.md
