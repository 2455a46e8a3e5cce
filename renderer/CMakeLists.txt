add_library(drt_renderer STATIC
  scene.cpp scene_json.cpp scene_gltf.cpp shapes.cpp environment.cpp image.cpp
  camera.cpp primary.cpp tracer.cpp shading.cpp renderer.cpp metrics.cpp texture.cpp)
target_include_directories(drt_renderer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drt_renderer
  PUBLIC drt_sampling drt_volumes glm::glm
  PRIVATE embree TBB::tbb PkgConfig::OIIO nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF)
