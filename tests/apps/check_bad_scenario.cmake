# `cotrans check` on a scenario made from BASE by replacing the text FIND with REPLACE (in which
# a literal \n is a line break and @DEEP@ stands for the character named DEEP (lparen, lbracket,
# minus) repeated DEEP_COUNT times, for the huge fuzzer-style inputs), written to OUT. Passes when
# the exit code is EXIT (default 2) and the output (stdout and stderr) matches the regular
# expression EXPECT.
#   cmake -DCLI=... -DBASE=... -DFIND=... -DREPLACE=... -DOUT=... -DEXPECT=... [-DEXIT=2]
#         [-DDEEP=lparen -DDEEP_COUNT=100000] [-DPAD_BYTES=n] -P check_bad_scenario.cmake
cmake_minimum_required(VERSION 3.22)  # CMP0053: "@DEEP@" stays literal in script mode
if(NOT DEFINED EXIT)
  set(EXIT 2)
endif()
file(READ "${BASE}" _text)
if(DEFINED FIND)
  string(FIND "${_text}" "${FIND}" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "'${FIND}' not found in ${BASE}")
  endif()
  string(REPLACE "\\n" "\n" REPLACE "${REPLACE}")
  if(DEFINED DEEP AND NOT DEEP STREQUAL "")
    if(DEEP STREQUAL "lparen")
      set(_c "(")
    elseif(DEEP STREQUAL "lbracket")
      set(_c "[")
    else()
      set(_c "-")
    endif()
    string(REPEAT "${_c}" ${DEEP_COUNT} _deep)
    string(REPLACE "@DEEP@" "${_deep}" REPLACE "${REPLACE}")
  endif()
  string(REPLACE "${FIND}" "${REPLACE}" _text "${_text}")
endif()
if(DEFINED PAD_BYTES AND PAD_BYTES GREATER 0)  # a comment that makes the file PAD_BYTES larger
  string(REPEAT "#" ${PAD_BYTES} _pad)
  string(APPEND _text "${_pad}\n")
endif()
file(WRITE "${OUT}" "${_text}")
execute_process(COMMAND "${CLI}" check "${OUT}" RESULT_VARIABLE _rc OUTPUT_VARIABLE _out
                ERROR_VARIABLE _err TIMEOUT 60)
string(LENGTH "${_out}${_err}" _len)
if(_len GREATER 4000)
  string(SUBSTRING "${_out}${_err}" 0 4000 _shown)
else()
  set(_shown "${_out}${_err}")
endif()
message("${_shown}")
if(NOT "${_rc}" STREQUAL "${EXIT}")
  message(FATAL_ERROR "exit code ${_rc}, expected ${EXIT}")
endif()
if(NOT "${_out}${_err}" MATCHES "${EXPECT}")
  message(FATAL_ERROR "the output does not match '${EXPECT}'")
endif()
