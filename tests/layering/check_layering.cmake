# The dependency rule of docs/DESIGN.md ("Layout"), checked on the sources: run as
#   cmake -DSOURCE_DIR=<repo> -P tests/layering/check_layering.cmake
# Each folder may include only the folders listed for it (and system or library headers); net/ and runtime/ may
# not include OpenCV or Embree at all. A violation fails with the file, the line's include and the rule.
set(rules
  "runtime|runtime"
  "net|net runtime synth/core"
  "synth/core|synth/core"
  "synth/io|synth/core synth/io"
  "synth/sfm|synth/core synth/io synth/sfm"
  "synth/embree|synth/core synth/embree"
  "synth/render|synth/core synth/io synth/embree synth/sfm synth/render"
  "synth/synthesis|synth/core synth/io synth/embree synth/synthesis"
  "apps/bench|apps/bench apps/mpi_launch.h net runtime synth"
  "apps/evaluation|apps/evaluation apps/bad_input.h apps/sift_options.h net runtime synth"
  "apps/report|apps/report apps/evaluation net runtime synth"
  "apps/workspace|apps/workspace apps/report apps/evaluation net runtime synth")
set(forbidden_in_engine "opencv2/" "embree3/")
set(failures "")
foreach(rule IN LISTS rules)
  string(REPLACE "|" ";" parts "${rule}")
  list(GET parts 0 folder)
  list(GET parts 1 allowed)
  string(REPLACE " " ", " allowed_text "${allowed}")
  string(REPLACE " " ";" allowed "${allowed}")
  file(GLOB_RECURSE sources "${SOURCE_DIR}/${folder}/*.h" "${SOURCE_DIR}/${folder}/*.cpp")
  foreach(source IN LISTS sources)
    file(STRINGS "${source}" includes REGEX "^#include [<\"]")
    file(RELATIVE_PATH name "${SOURCE_DIR}" "${source}")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^#include [<\"]([^>\"]+)[>\"].*" "\\1" header "${line}")
      if(folder STREQUAL "net" OR folder STREQUAL "runtime")
        foreach(bad IN LISTS forbidden_in_engine)
          if(header MATCHES "^${bad}")
            list(APPEND failures "${name}: ${line} (${folder}/ never uses OpenCV or Embree)")
          endif()
        endforeach()
      endif()
      # Project headers name their folder: apps/, net/, runtime/, synth/…, shaders/ (generated), tests/.
      if(NOT header MATCHES "^(apps|net|runtime|synth|tests)/")
        continue()
      endif()
      set(ok FALSE)
      foreach(a IN LISTS allowed)
        if(header MATCHES "^${a}/" OR header STREQUAL a)
          set(ok TRUE)
        endif()
      endforeach()
      if(NOT ok)
        list(APPEND failures "${name}: ${line} (${folder}/ may include only ${allowed_text})")
      endif()
    endforeach()
  endforeach()
endforeach()
if(failures)
  list(JOIN failures "\n  " text)
  message(FATAL_ERROR "layering: includes against docs/DESIGN.md's rule:\n  ${text}")
endif()
message(STATUS "layering: every include follows docs/DESIGN.md's rule")
