# sppnet_embed_json(HEADER <path> NAMESPACE <ns> ARRAY <name> FILES <name>=<file.json> …)
# Writes a header declaring `inline constexpr std::array<std::pair<const char*, const char*>, N> <name>` in
# namespace <ns>, each pair a name and its file's text, so that an installed binary needs no source tree. The
# header is rewritten only when its text changes (no rebuild otherwise), and CMake reconfigures when a file does.
function(sppnet_embed_json)
  cmake_parse_arguments(E "" "HEADER;NAMESPACE;ARRAY" "FILES" ${ARGN})
  set(entries "")
  set(count 0)
  foreach(item IN LISTS E_FILES)
    string(REPLACE "=" ";" parts "${item}")
    list(GET parts 0 name)
    list(GET parts 1 file)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
    file(READ ${file} text)
    string(APPEND entries "    std::pair<const char*, const char*>{\"${name}\", R\"sppnet_asset(${text})sppnet_asset\"},\n")
    math(EXPR count "${count} + 1")
  endforeach()
  file(WRITE ${E_HEADER}.new
    "#pragma once\n// Generated from assets/ by cmake/embed_json.cmake; do not edit.\n#include <array>\n#include <utility>\n\n"
    "namespace ${E_NAMESPACE} {\ninline constexpr std::array<std::pair<const char*, const char*>, ${count}> ${E_ARRAY} = {\n"
    "${entries}};\n}  // namespace ${E_NAMESPACE}\n")
  configure_file(${E_HEADER}.new ${E_HEADER} COPYONLY)
endfunction()
