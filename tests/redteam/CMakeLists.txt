# RedTeam.Quick: the representative subset of the red team's bad inputs and the signal faults
# (tests/redteam/README.md), run against the memdem of this build. It is the acceptance test of issue 13 and
# fails on 475f249 by design (crashes, hangs, wrong exit statuses). Full table: scripts/redteam.sh.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  if(DEFINED ENV{MEMDEM_DATA_PATH})
    set(redteam_data_path "$ENV{MEMDEM_DATA_PATH}")
  else()
    set(redteam_data_path "${MEMDEM_SHARED_DIR}/data/ground_motions")
  endif()
  add_test(NAME RedTeam.Quick
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/redteam.py --quick
                   --memdem $<TARGET_FILE:memdem> --out ${CMAKE_BINARY_DIR}/redteam-quick)
  set_tests_properties(RedTeam.Quick PROPERTIES LABELS redteam TIMEOUT 600 RUN_SERIAL TRUE
                       ENVIRONMENT "MEMDEM_DATA_PATH=${redteam_data_path}")
endif()
