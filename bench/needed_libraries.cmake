# cmake -DEXE=... -DREADELF=... -DOUT=... -P needed_libraries.cmake: writes a response file that
# links the shared libraries EXE needs (its DT_NEEDED entries), in its order, as -l:NAME.
execute_process(COMMAND ${READELF} -d ${EXE} OUTPUT_VARIABLE dynamic COMMAND_ERROR_IS_FATAL ANY)
string(REGEX MATCHALL "Shared library: \\[[^]]+\\]" entries "${dynamic}")
set(flags "")
foreach(entry IN LISTS entries)
  string(REGEX REPLACE "Shared library: \\[([^]]+)\\]" "-l:\\1" flag "${entry}")
  string(APPEND flags "${flag}\n")
endforeach()
file(WRITE ${OUT} "${flags}")
