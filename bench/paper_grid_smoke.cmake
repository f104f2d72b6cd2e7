# CTest smoke check of bench/paper_grid.py (bench/CMakeLists.txt): 2 frequencies x 1 amplitude on
# an 8 mm bed (about 160 particles), 2 cycles, one k_n, in a fresh folder (a few seconds); the JSON
# it prints parses and its --check finds every field docs/twin.md cites present and finite.
# Usage: cmake -DPYTHON=<python3> -DSCRIPT=<paper_grid.py> -DEXE=<rigtwin> -DWORK=<folder> -P paper_grid_smoke.cmake
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND ${PYTHON} ${SCRIPT} --rigtwin ${EXE} --dir ${WORK} --amplitudes-mm 0.3
                        --frequencies-hz 30,35 --cycles 2 --particles 60 --fill-height-mm 8
                        --kn-fill-height-mm 8 --kn-n-m 0.1 --nice 0
                OUTPUT_FILE "${WORK}/paper_grid.json" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "paper_grid.py exited with ${rc}: ${err}")
endif()
execute_process(COMMAND ${PYTHON} ${SCRIPT} --check "${WORK}/paper_grid.json" RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "paper_grid.py --check failed")
endif()
