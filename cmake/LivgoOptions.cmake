# Project-wide compile settings, applied through an interface target so third-party code
# (included as SYSTEM) is not held to the project's warning level.
add_library(livgo_warnings INTERFACE)
target_compile_options(livgo_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wnon-virtual-dtor>
  $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>)

if(LIVGO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# livgo_add_library(NAME SOURCES... DEPS...): one library target per folder, includes from the
# repository root so code says #include "core/time.hpp".
function(livgo_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE livgo_warnings PUBLIC ${ARG_DEPS})
endfunction()
