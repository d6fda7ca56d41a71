# ctest script: every struct in an IDL file is @final, and no @appendable, @mutable or
# @optional appears (Cyclone would switch to XCDR2, which Fast DDS 2.9 cannot read).
# Usage: cmake -DIDL_FILE=<file.idl> -P check_idl_final.cmake
if(NOT IDL_FILE OR NOT EXISTS "${IDL_FILE}")
  message(FATAL_ERROR "IDL_FILE='${IDL_FILE}': expected an existing .idl file")
endif()
file(READ "${IDL_FILE}" text)
# Drop comments so that prose mentioning the annotations does not count.
string(REGEX REPLACE "/\\*([^*]|\\*+[^*/])*\\*+/" "" text "${text}")
string(REGEX REPLACE "//[^\n]*" "" text "${text}")

foreach(forbidden appendable mutable optional extensibility)
  if(text MATCHES "@${forbidden}")
    message(FATAL_ERROR "${IDL_FILE}: @${forbidden} is not allowed (Fast DDS 2.9 cannot read XCDR2)")
  endif()
endforeach()

string(REGEX MATCHALL "(@[a-z_]+[ \t\r\n]+)*struct[ \t\r\n]+[A-Za-z_][A-Za-z0-9_]*" structs "${text}")
list(LENGTH structs n)
if(n EQUAL 0)
  message(FATAL_ERROR "${IDL_FILE}: no struct found")
endif()
foreach(s IN LISTS structs)
  if(NOT s MATCHES "@final")
    string(REGEX REPLACE "[ \t\r\n]+" " " s "${s}")
    message(FATAL_ERROR "${IDL_FILE}: '${s}' is not @final")
  endif()
endforeach()
message(STATUS "${IDL_FILE}: ${n} structs, all @final")
