# One executable per test file, registered with ctest.
file(GLOB ORTHOGRASP_CPP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${ORTHOGRASP_CPP_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE orthograsp_kernel)
  # cpp/src: the kernel's internal headers (dynamic/*.hpp), for the tests of its parts.
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/cpp/src)
  add_test(NAME ${name} COMMAND ${name})
endforeach()
