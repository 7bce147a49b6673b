sppnet_gtest(test_synth_conventions test_conventions.cpp LIBS sppnet_io)
# Atomic writes: whole files, through links, never over a FIFO or a folder.
sppnet_gtest(test_synth_atomic_write test_atomic_write.cpp LIBS sppnet_core)
sppnet_gtest(test_synth_nvm test_nvm.cpp LIBS sppnet_io)
# NVM files written by COLMAP's own export (skipped without `colmap`): origin and radial conventions.
sppnet_gtest(test_synth_nvm_colmap test_nvm_colmap.cpp LIBS sppnet_io)
sppnet_gtest(test_synth_cambridge test_cambridge.cpp LIBS sppnet_io)
sppnet_gtest(test_synth_colmap test_colmap.cpp ../support/colmap_writer.cpp LIBS sppnet_io)
sppnet_gtest(test_synth_colmap_errors test_colmap_errors.cpp ../support/colmap_writer.cpp LIBS sppnet_io)
sppnet_gtest(test_synth_view_store test_view_store.cpp LIBS sppnet_io)
sppnet_gtest(test_synth_workspace test_workspace.cpp LIBS sppnet_io)
sppnet_gtest(test_synth_sift test_sift.cpp LIBS sppnet_sift)
# Images read through their container check: damaged files named before libpng or libjpeg print anything.
sppnet_gtest(test_synth_image_file test_image_file.cpp LIBS sppnet_sift)
sppnet_gtest(test_synth_colmap_database test_colmap_database.cpp LIBS sppnet_io SQLite::SQLite3)
sppnet_gtest(test_synth_seven_scenes test_seven_scenes.cpp ../support/colmap_writer.cpp LIBS sppnet_io)
sppnet_gtest(test_synth_view_lookup test_view_lookup.cpp LIBS sppnet_io)
sppnet_gtest(test_synth_synthesis test_synthesis_poses.cpp test_synthesis_views.cpp test_synthesis_realism.cpp test_synthesis_store.cpp
  test_synthesis_shards.cpp test_synthesis_at_poses.cpp test_scale_window.cpp test_surface_transfer.cpp
  LIBS sppnet_synthesis)
# Map building from known poses: pairs, matching (against OpenCV's brute force), epipolar checks, tracks,
# triangulation and the whole mapper on known geometry.
sppnet_gtest(test_synth_mapping_geometry test_mapping_geometry.cpp LIBS sppnet_mapping)
sppnet_gtest(test_synth_mapping_matching test_mapping_matching.cpp LIBS sppnet_mapping sppnet_sift)
sppnet_gtest(test_synth_mapping_tracks test_mapping_tracks.cpp LIBS sppnet_mapping)
sppnet_gtest(test_synth_mapping_triangulation test_mapping_triangulation.cpp LIBS sppnet_mapping)
# The demo renderer (synth/render): geometry, rays, shading, textures, paths, written datasets.
sppnet_gtest(test_synth_render_geometry test_render_geometry.cpp LIBS sppnet_render)
sppnet_gtest(test_synth_render_dataset test_render_dataset.cpp LIBS sppnet_render sppnet_sift
  nlohmann_json::nlohmann_json)
