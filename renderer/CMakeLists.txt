# The render core, in folders by stage (docs/architecture.md): scene/ (model and loaders, no Embree),
# trace/ (the Embree boundary), kernels/ (lane formulas both twins run), integrator/ (packet and naive),
# film/ (filter, accumulation, images), and the facade renderer.{h,cpp}.
add_library(drt_renderer STATIC
  scene/scene.cpp scene/instances.cpp scene/scene_json.cpp scene/scene_gltf.cpp scene/shapes.cpp scene/tangents.cpp scene/environment.cpp
  scene/json_objects.cpp scene/gltf_reader.cpp scene/gltf_materials.cpp scene/texture.cpp scene/camera.cpp
  trace/tracer.cpp trace/embree_scene.cpp trace/user_geometry.cpp
  kernels/light.cpp kernels/environment_light.cpp kernels/material.cpp
  integrator/camera_stage.cpp integrator/volume_stage.cpp integrator/metallic_roughness.cpp
  integrator/packet/shade_stage.cpp integrator/packet/bounce_stage.cpp integrator/packet/metallic_roughness_stage.cpp integrator/packet/scheduler.cpp integrator/packet/ray_order.cpp
  integrator/naive/naive_shade.cpp integrator/naive/recursion.cpp
  film/image.cpp film/metrics.cpp film/film.cpp film/filter.cpp film/background_writer.cpp
  renderer.cpp progressive.cpp traversal.cpp)
target_include_directories(drt_renderer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drt_renderer
  PUBLIC drt_common drt_sampling drt_volumes glm::glm
  PRIVATE embree TBB::tbb PkgConfig::OIIO nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF)
