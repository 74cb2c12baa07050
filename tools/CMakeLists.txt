foreach(tool curvature dump)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${tool}_main.cpp)
  if(EXISTS ${src})
    add_executable(ar-${tool} ${src})
    target_link_libraries(ar-${tool} PRIVATE apparent_relief CLI11::CLI11)
    target_compile_options(ar-${tool} PRIVATE ${AR_WARNINGS})
  endif()
endforeach()

# --- ar_viewer_core: the viewer's device-independent parts (CPU ARM canvas, ...) ------------
# A static library of its own so that the tests (tests/test_arm_canvas.cpp) link it without
# the viewer executable; the ar-view executable, when added here, links it too.
add_library(ar_viewer_core STATIC ${CMAKE_CURRENT_SOURCE_DIR}/viewer/arm_canvas.cpp)
target_include_directories(ar_viewer_core PUBLIC ${AR_SOURCE_DIR})
target_link_libraries(ar_viewer_core PUBLIC apparent_relief)
target_compile_options(ar_viewer_core PRIVATE ${AR_WARNINGS})
