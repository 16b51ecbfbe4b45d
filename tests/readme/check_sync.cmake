# Fails unless README.md contains tests/readme/example.c verbatim.
file(READ ${README} readme)
file(READ ${EXAMPLE} example)
string(FIND "${readme}" "${example}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "README.md does not contain tests/readme/example.c verbatim: update the README's example")
endif()
