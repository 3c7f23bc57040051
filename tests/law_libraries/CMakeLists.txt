# Law libraries for law_library_test: the example law, and broken ones.
flotilla_add_law_library(test_gradient_law ${FLOTILLA_SOURCE_DIR}/examples/custom_law/gradient_law.cc)
foreach(name bad_version no_entry_points no_laws throwing taken_name hostile)
  flotilla_add_law_library(test_${name} ${name}.cc)
endforeach()
set_target_properties(test_gradient_law test_bad_version test_no_entry_points test_no_laws test_throwing test_taken_name test_hostile
                      PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/law_libraries)
