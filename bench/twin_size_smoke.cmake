# CTest smoke check of bench/twin_size_study.py (bench/CMakeLists.txt): two sizes just above the
# twin's 20-radii floor, one replica, a short cap and a coarse step, so it runs in about a
# minute; the JSON parses, holds the keys docs/twin.md and docs/performance.md read, and its
# numbers are finite. The physics of such short runs is not checked here (docs/twin_size.json is
# the real study). Usage: cmake -DPYTHON=<python3> -DSCRIPT=<twin_size_study.py> -DEXE=<rigtwin>
#                                -DWORK=<folder> -P twin_size_smoke.cmake
file(REMOVE_RECURSE ${WORK})
# 800 is the twin's floor for the demo's 30 mm container (20 mean radii across: 806 particles); the
# two sizes run at once, one replica each, at a coarse step (5e-6 s fails in the settle: overlap
# > 0.2 r), ~30 s of one core each. The stop rule with 3-cycle windows and a cap of 12: a replica
# that settles is predicted by its plateau if no law is identified (8 cycles without the rule
# left a 9-reading series without a law once session 9's engine changes moved the trajectories
# by round-off, and the run exited 2).
execute_process(COMMAND ${PYTHON} ${SCRIPT} --rigtwin ${EXE} --sizes 800,900 --replicas 1 --jobs 1
                        --parallel-configs 2 --dt-s 4e-6 --cycles 12 --settle-window-cycles 3
                        --front --front-configs "" --dir ${WORK}
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "twin_size_study.py exited with ${rc}: ${err}")
endif()
foreach(path
    "program" "command" "commit" "machine;cpu_model" "machine;cpu_cores" "total_cpu_s" "total_wall_s"
    "runs;0;packing_density_bulk_eq8" "runs;0;packing_density_bulk_eq8_u" "runs;0;law" "runs;0;converged"
    "runs;0;particles" "runs;0;replicas" "runs;0;cpu_s" "runs;0;wall_s" "runs;1;particles"
    "size_fit;rho_inf" "size_fit;rho_inf_u" "size_fit;c" "size_fit;c_u"
    "size_fit;size_error;0;size_error" "size_fit;size_error;0;size_error_u"
    "front;points;0;abs_error_vs_reference" "front;points;0;on_front")
  string(JSON value ERROR_VARIABLE jerr GET "${out}" ${path})
  if(jerr)
    message(FATAL_ERROR "key ${path}: ${jerr}")
  endif()
endforeach()
# Finite numbers: json.dump writes NaN / Infinity as bare words, which string(JSON) rejects above;
# check the values as well.
foreach(path "size_fit;rho_inf" "size_fit;rho_inf_u" "size_fit;c" "size_fit;c_u"
             "runs;0;packing_density_bulk_eq8" "runs;1;packing_density_bulk_eq8")
  string(JSON value GET "${out}" ${path})
  if(NOT value MATCHES "^-?[0-9]+(\\.[0-9]+)?([eE][-+]?[0-9]+)?$")
    message(FATAL_ERROR "${path} = ${value} is not a finite number")
  endif()
endforeach()
string(JSON rho GET "${out}" runs 0 packing_density_bulk_eq8)
if(rho LESS 0.3 OR rho GREATER 0.75)
  message(FATAL_ERROR "packing density ${rho} outside 0.3-0.75: the run is broken")
endif()
