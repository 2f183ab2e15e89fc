file(GLOB ORTHOGRASP_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core MODULE ${ORTHOGRASP_BINDING_SOURCES})
target_link_libraries(_core PRIVATE orthograsp_kernel)
install(TARGETS _core DESTINATION orthograsp)
