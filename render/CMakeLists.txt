# EGL rendering, RBF deformation, the avatar: issue 5. An interface library until then.
add_library(th_render INTERFACE)
add_library(th::render ALIAS th_render)
target_link_libraries(th_render INTERFACE th::tracking)
