# CTest smoke check of accuracy_pareto (bench/CMakeLists.txt): one collision point and one bed
# point (--smoke, a few seconds), the JSON parses and holds the keys docs/performance.md and
# bench/perf_report.py read. Usage: cmake -DEXE=<accuracy_pareto> -P pareto_smoke.cmake
execute_process(COMMAND ${EXE} --smoke OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "accuracy_pareto --smoke exited with ${rc}")
endif()
foreach(path
    "program" "precisions;0;name" "total_cpu_s" "total_wall_s"
    "youngs_moduli;0;rayleigh_time_s" "youngs_moduli;0;default_time_step;dt_s"
    "youngs_moduli;0;collision_reference;restitution" "youngs_moduli;0;bed_reference;phi_vibrated"
    "youngs_moduli;0;points;0;collision;restitution_rel_error"
    "youngs_moduli;0;points;0;collision;contact_time_rel_error"
    "youngs_moduli;0;points;0;collision;cpu_s"
    "youngs_moduli;0;points;0;bed;phi_settled_abs_error"
    "youngs_moduli;0;points;0;bed;phi_vibrated_abs_error"
    "youngs_moduli;0;points;0;bed;cpu_s" "youngs_moduli;0;points;0;bed;wall_s")
  string(JSON value ERROR_VARIABLE err GET "${out}" ${path})
  if(err)
    message(FATAL_ERROR "key ${path}: ${err}")
  endif()
endforeach()
# The restitution at 0.4 t_R is within a few per cent (docs/performance.md); 10 % means broken.
string(JSON e GET "${out}" youngs_moduli 0 points 0 collision restitution_rel_error)
if(e GREATER 0.1)
  message(FATAL_ERROR "restitution error ${e} > 0.1")
endif()
