# flotilla_add_law_library(NAME SOURCES...), in Flotilla's tree and in its installed package.
# A law library: a shared module that `flotilla --law-library` and flotilla.load_law_library
# load. Only its FLOTILLA_LAW_LIBRARY entry points are exported; its copy of Flotilla's static
# libraries stays private to it (--exclude-libs), so nothing it holds clashes with the loader's.
function(flotilla_add_law_library name)
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE Flotilla::controllers)
  target_compile_features(${name} PRIVATE cxx_std_17)
  set_target_properties(${name} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(${name} PRIVATE "LINKER:--exclude-libs,ALL")
  # every symbol resolved at link time; not under sanitizers, whose runtime is the program's
  if(NOT FLOTILLA_SANITIZE)
    target_link_options(${name} PRIVATE "LINKER:--no-undefined")
  endif()
endfunction()

