# A formation law of one's own, built out of Flotilla's tree against its installed package:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<Flotilla's install prefix> && cmake --build build
#   flotilla run <scene> --law-library build/libgradient_law.so --law gradient --out out
cmake_minimum_required(VERSION 3.20)
project(custom_law LANGUAGES CXX)

find_package(Flotilla 0.1 REQUIRED)

# the law library: a MODULE with Flotilla's law API, and nothing else exported
flotilla_add_law_library(gradient_law gradient_law.cc)

# its test: load the library as Flotilla does, and check what the law computes
find_package(GTest REQUIRED)
enable_testing()
add_executable(gradient_law_test test/gradient_law_test.cc)
target_link_libraries(gradient_law_test PRIVATE Flotilla::controllers GTest::gtest_main)
target_compile_definitions(gradient_law_test PRIVATE GRADIENT_LAW_LIBRARY="$<TARGET_FILE:gradient_law>")
add_dependencies(gradient_law_test gradient_law)
add_test(NAME gradient_law_test COMMAND gradient_law_test)

# the paper's scene with this law, on both of Flotilla's MuJoCo engines against the analytic model
foreach(engine vessels single)
  add_test(NAME gradient_law_compare_${engine}
           COMMAND Flotilla::flotilla compare ${FLOTILLA_SCENES_DIR}/paper_four_usv.xml --law-library $<TARGET_FILE:gradient_law>
                   --law gradient --engine ${engine} --duration 20 --tolerance 1e-6)
endforeach()
