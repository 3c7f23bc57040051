add_library(flotilla_scene scene.cc generate.cc mjcf_facts.cc split.cc footprints.cc)
target_include_directories(flotilla_scene PUBLIC include)
target_link_libraries(flotilla_scene PUBLIC flotilla_formation flotilla_controllers flotilla_geometry flotilla_hydrodynamics mujoco::mujoco PRIVATE tinyxml2::tinyxml2)
flotilla_warnings(flotilla_scene)
