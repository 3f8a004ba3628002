# cmake -DINPUT=<file> -DOUTPUT=<header> -DNAME=<identifier> -P embed_text.cmake
# Writes a header defining `inline constexpr char NAME[]` with the text of INPUT (a raw string
# literal), so a binary carries a file it needs at run time.
file(READ ${INPUT} text)
set(delim "cotrans_embed")
string(FIND "${text}" ")${delim}\"" found)
if(NOT found EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter )${delim}\"")
endif()
file(WRITE ${OUTPUT}.tmp
  "// Generated from ${INPUT} by cmake/embed_text.cmake. Do not edit.\n#pragma once\n\n"
  "inline constexpr char ${NAME}[] = R\"${delim}(${text})${delim}\";\n")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUTPUT}.tmp)
