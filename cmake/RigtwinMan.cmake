# Man pages from the command's own --help (help2man, Debian's help2man package): rigtwin.1 and
# one rigtwin-<command>.1 per subcommand, so `man rigtwin-twin` says what `rigtwin twin --help`
# says. Each subcommand is run through a small bash wrapper (`exec -a rigtwin`), so its usage line
# reads "rigtwin twin ...", not the build folder's path; the version is given, as subcommands
# take no --version. Run by app/CMakeLists.txt's `man` target:
#   cmake -DEXE=<rigtwin> -DHELP2MAN=<help2man> -DOUT=<folder> -DVERSION=<x.y.z> -P RigtwinMan.cmake
file(MAKE_DIRECTORY ${OUT}/wrap)
execute_process(COMMAND ${EXE} --help OUTPUT_VARIABLE help RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} --help failed (${rc})")
endif()
# "Subcommands:" then one "  name   description" line each; a page per subcommand and per
# subcommand of those (rigtwin-twin-run.1 for `rigtwin twin run`).
set(pages rigtwin)
set(name_rigtwin "digital twin and data acquisition for a three-axis powder-vibration rig")
function(rigtwin_man_subcommands help prefix words)
  if(NOT help MATCHES "\nSubcommands:\n")
    return()
  endif()
  string(REGEX REPLACE ".*\nSubcommands:\n" "" subs "${help}")
  string(REPLACE "\n" ";" lines "${subs}")
  foreach(line IN LISTS lines)
    if(line MATCHES "^  ([a-z][a-z-]*) +(.*)$")
      set(cmd ${CMAKE_MATCH_1})
      set(page ${prefix}-${cmd})
      set(pages ${pages} ${page} PARENT_SCOPE)
      list(APPEND pages ${page})
      set(name_${page} "${CMAKE_MATCH_2}")
      set(name_${page} "${name_${page}}" PARENT_SCOPE)
      file(WRITE ${OUT}/wrap/${page} "#!/bin/bash\nexec -a rigtwin ${EXE} ${words} ${cmd} \"$@\"\n")
      file(CHMOD ${OUT}/wrap/${page} PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
           GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
      if(prefix STREQUAL "rigtwin")
        execute_process(COMMAND ${EXE} ${cmd} --help OUTPUT_VARIABLE sub_help)
        rigtwin_man_subcommands("${sub_help}" ${page} "${cmd}")
        set(pages ${pages} PARENT_SCOPE)
        foreach(p IN LISTS pages)
          set(name_${p} "${name_${p}}" PARENT_SCOPE)
        endforeach()
      endif()
    endif()
  endforeach()
  set(pages ${pages} PARENT_SCOPE)
endfunction()
rigtwin_man_subcommands("${help}" rigtwin "")
file(WRITE ${OUT}/wrap/rigtwin "#!/bin/bash\nexec -a rigtwin ${EXE} \"$@\"\n")
file(CHMOD ${OUT}/wrap/rigtwin PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
     WORLD_READ WORLD_EXECUTE)
foreach(page IN LISTS pages)
  execute_process(COMMAND ${HELP2MAN} --no-info --no-discard-stderr --version-string=${VERSION}
                          "--name=${name_${page}}" --section=1 --source=rigtwin --output=${OUT}/${page}.1
                          ${OUT}/wrap/${page}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "help2man ${page} failed (${rc}): ${err}")
  endif()
endforeach()
file(REMOVE_RECURSE ${OUT}/wrap)
list(LENGTH pages n)
message(STATUS "rigtwin: ${n} man pages in ${OUT}")
