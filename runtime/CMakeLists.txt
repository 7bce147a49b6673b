# Vulkan compute only: knows nothing of neural nets, links no OpenCV or Embree.
add_library(sppnet_runtime STATIC
  error.cpp vulkan_api.cpp context.cpp buffer.cpp kernel.cpp recording.cpp recording_chain.cpp shaders.cpp)
target_link_libraries(sppnet_runtime PUBLIC Vulkan::Headers sppnet_shaders ${CMAKE_DL_LIBS})
target_compile_definitions(sppnet_runtime PUBLIC VK_NO_PROTOTYPES)
