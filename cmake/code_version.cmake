# Writes OUT (a header defining SEMAP_CODE_VERSION) from `git describe` at build time, touching it
# only when the version changes: artifacts name the commit they were built from, not the one the
# build folder was configured at.
execute_process(COMMAND git describe --always --dirty --abbrev=12
  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE describe OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT describe)
  set(describe "unknown")
endif()
set(text "#pragma once\n#define SEMAP_CODE_VERSION \"${VERSION}+${describe}\"\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
