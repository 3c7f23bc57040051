add_library(flotilla_io output_file.cc)
target_include_directories(flotilla_io PUBLIC include)
flotilla_warnings(flotilla_io)
